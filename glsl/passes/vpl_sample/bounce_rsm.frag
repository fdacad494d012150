#version 450 core
// Texel of a further-bounce RSM: the source VPL (flux Φ_j, scaled by 1 / its selection probability) sends
// Φ_j cos θ / π per steradian; the texel covers ω_p = (4 / (1 + r²)²) · (2 / R)² sr of its paraboloid map, so the
// surface seen there reflects Φ_p = ρ · Φ_j · cos θ / π · ω_p · τ · cos θ_s / cos θ_g (τ: the medium between them, 1
// without one; the last factor 1 for flat shading, common/shading_normal.glsl); the texel's normal is the geometric
// one.
#include "common/frame.glsl"
#include "common/math.glsl"
#include "common/paraboloid.glsl"
#include "common/shading_normal.glsl"
// vpl_light: the medium between the source and the texel (marched; vpl_transmittance runs later).
#include "common/vpl_light.glsl"
#include "common/vpls.glsl"
#include "passes/vpl_sample/source.glsl"
#include "shared/Bindings.h"

layout(location = 0) in vec3 vPosition;
layout(location = 1) in vec3 vNormal;
layout(location = 2) in vec2 vUv;

uniform int uResolution;     // texels a side
uniform float uFar;          // m: distances are stored divided by this
uniform vec3 uAlbedo;
uniform int uHasAlbedoTexture;
layout(binding = ML_UNIT_ALBEDO_TEXTURE) uniform sampler2D uAlbedoTexture;

layout(location = 0) out vec4 oPosition;  // xyz world position (m), w = 1
layout(location = 1) out vec4 oNormal;    // xyz unit normal on the source's side, w = 1
layout(location = 2) out vec4 oFlux;      // rgb reflected flux Φ_p (W), w = solid angle ω_p (sr)

// Points nearer to the source than this are its own surface (m).
const float ML_BOUNCE_MIN_DISTANCE = 1e-4;

void main() {
  // Interpolated positions are affine combinations of the triangle's vertices, so they and their derivatives
  // lie in its plane, whatever the (non-linear) projection.
  vec3 planeNormal = cross(dFdx(vPosition), dFdy(vPosition));
  VplGpu vpl = uVpls[sourceVpl()];
  vec3 origin = vpl.positionBounce.xyz, n = vpl.normal.xyz, t, b;
  orthonormalFrame(n, t, b);
  vec2 uv = gl_FragCoord.xy / float(uResolution) * 2.0 - 1.0;
  if (dot(uv, uv) >= 1.0) discard;
  vec3 local = directionFromParaboloid(uv);
  vec3 dir = t * local.x + b * local.y + n * local.z;

  float interpolatedDistance = length(vPosition - origin);
  float denom = dot(dir, planeNormal);
  float dist = interpolatedDistance;
  if (abs(denom) > 1e-6 * length(planeNormal)) {
    float exact = dot(vPosition - origin, planeNormal) / denom;
    // The texel's ray meets the plane behind the source: this texel is outside the true triangle.
    if (exact <= 0.0) discard;
    // Beyond the triangle (a texel the straight-edged proxy covers but the true triangle does not) the plane can
    // run off nearly parallel to the ray; keep the interpolated point there.
    if (exact < 2.0 * interpolatedDistance + ML_BOUNCE_MIN_DISTANCE) dist = exact;
  }
  if (!(dist > ML_BOUNCE_MIN_DISTANCE) || local.z <= 0.0) discard;
  vec3 p = origin + dist * dir;

  // Degenerate (zero) vertex normals fall back to the triangle's plane, then to facing the source.
  vec3 sn = dot(vNormal, vNormal) > 1e-20 ? vNormal : planeNormal;
  sn = dot(sn, sn) > 1e-30 ? normalize(sn) : -dir;
  if (dot(sn, origin - p) < 0.0) sn = -sn;
  vec3 albedo = uAlbedo;
  if (uHasAlbedoTexture != 0) albedo *= texture(uAlbedoTexture, vUv).rgb;
  float texelArea = 4.0 / float(uResolution * uResolution);
  float omega = paraboloidSolidAngleDensity(uv) * texelArea;
  vec3 g = facingGeometricNormal(planeNormal, sn, -dir);
  oPosition = vec4(p, 1.0);
  oNormal = vec4(g, 1.0);
  oFlux = vec4(albedo * vpl.flux.rgb *
                   (sourceScale() * local.z * ML_INV_PI * omega * shadingCosineRatio(g, sn, -dir) *
                    vplTransmittance(sourceVpl(), vpl, p)),
               omega);
  gl_FragDepth = clamp(dist / uFar, 0.0, 1.0);
}
