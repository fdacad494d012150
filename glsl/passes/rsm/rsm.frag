#version 450 core
// Reflective shadow map texel (engine/README.md, Formulas): Φ_p = ρ · I(ω) · ω_p · cos θ_s / cos θ_g, with ω_p the
// exact solid angle of the texel of the light's square perspective frustum (the exact value is
// perspectiveTexelSolidAngle in ManyLightMath.h) and the ratio of the light's cosines to the shading and the geometric
// normal (1 for flat shading; common/shading_normal.glsl); the texel's normal is the geometric one.
#include "common/media_light.glsl"
#include "common/shading_normal.glsl"
#include "common/spot.glsl"
#include "shared/Bindings.h"

layout(location = 0) in vec3 vPosition;
layout(location = 1) in vec3 vNormal;
layout(location = 2) in vec2 vUv;

uniform int uLight;
uniform int uResolution;  // texels a side
uniform vec3 uAlbedo;
uniform int uHasAlbedoTexture;
layout(binding = ML_UNIT_ALBEDO_TEXTURE) uniform sampler2D uAlbedoTexture;

layout(location = 0) out vec4 oPosition;  // xyz world position (m), w = 1
layout(location = 1) out vec4 oNormal;    // xyz unit normal on the light's side, w = 1
layout(location = 2) out vec4 oFlux;      // rgb reflected flux Φ_p (W), w = solid angle ω_p (sr)

// Solid angle of the square [c − h/2, c + h/2]² on the plane at unit distance: ∫ (1 + x² + y²)^(−3/2) dx dy
// by 2×2 Gauss–Legendre (relative error ~h⁴). The closed form (a sum of four atans) loses three digits to
// cancellation in single precision for small texels.
float texelSolidAngle(vec2 centre, float h) {
  const float kGauss = 0.28867513;  // 1 / (2√3)
  float sum = 0.0;
  for (int j = 0; j < 4; ++j) {
    vec2 q = centre + h * kGauss * vec2((j & 1) == 0 ? -1.0 : 1.0, (j & 2) == 0 ? -1.0 : 1.0);
    float r2 = 1.0 + dot(q, q);
    sum += inversesqrt(r2 * r2 * r2);
  }
  return 0.25 * sum * h * h;
}

void main() {
  SpotLightGpu light = uSpotLights[uLight];
  vec3 toPoint = vPosition - light.positionCosCutoff.xyz;
  float d = length(toPoint);
  // Interpolated positions lie in the triangle's plane, and so do their derivatives.
  vec3 plane = cross(dFdx(vPosition), dFdy(vPosition));
  // Degenerate (zero) vertex normals fall back to the triangle's plane, then to facing the light.
  vec3 n = vNormal;
  if (!(dot(n, n) > 1e-20)) n = plane;
  vec3 toLight = -toPoint / max(d, 1e-30);
  n = dot(n, n) > 1e-30 ? normalize(n) : toLight;
  if (dot(n, toPoint) > 0.0) n = -n;  // two-sided: the side the light sees
  vec3 g = facingGeometricNormal(plane, n, toLight);
  vec3 albedo = uAlbedo;
  if (uHasAlbedoTexture != 0) albedo *= texture(uAlbedoTexture, vUv).rgb;

  float tanHalfFov = tan(min(light.intensityCutoff.w * ML_SPOT_SHADOW_FOV_MARGIN, ML_SPOT_SHADOW_MAX_HALF_FOV));
  float texelStep = 2.0 * tanHalfFov / float(uResolution);
  vec2 centre = -tanHalfFov + (floor(gl_FragCoord.xy) + 0.5) * texelStep;
  float omega = texelSolidAngle(centre, texelStep);

  float falloff = d > 0.0 ? spotFalloff(light, toPoint / d) : 0.0;
  oPosition = vec4(vPosition, 1.0);
  oNormal = vec4(g, 1.0);
  // The medium between the light and the texel dims the flux it reflects (1 without one).
  oFlux = vec4(albedo * light.intensityCutoff.rgb *
                   (falloff * omega * shadingCosineRatio(g, n, toLight) * lightTransmittance(uLight, vPosition)),
               omega);
}
