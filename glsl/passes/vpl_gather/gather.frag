#version 450 core
// Bounded VPL gather (engine/README.md, Formulas), before the albedo: per pixel x, over surface, medium and emitter
// VPLs (the emitter VPLs' share of E_b goes to its own output: direct light from emitters),
//   E_b(x) = Σ_i Φ_i/π · min(G(x, y_i), b) · V(x, y_i) τ,   E_r(x) = Σ_i Φ_i/π · max(G − b, 0) · V τ,
// G = cos⁺θ_x cos⁺θ_i / ‖x − y_i‖²; a medium VPL adds Φ_i p(θ_i) cos⁺θ_x min(1/d², b) V τ (and its residual).
// τ: the medium's transmittance between VPL and receiver (1 without a medium). With interleaved sampling [Seg06] the pixel in block position s of a k×k
// block sums only VPLs i ≡ s (mod k²) and scales by k²; the resolve pass blurs the blocks back together.
#include "common/frame.glsl"
#include "common/vpl_light.glsl"
#include "common/vpl_visibility.glsl"
#include "shared/Bindings.h"

layout(binding = ML_UNIT_GBUFFER_POSITION) uniform sampler2D uPosition;
layout(binding = ML_UNIT_GBUFFER_NORMAL) uniform sampler2D uNormal;

uniform int uCount;           // VPL slots in the list
uniform float uBound;         // b (1/m²); negative: no bound (b = ∞)
uniform int uInterleave;      // k

layout(location = 0) out vec4 oBounded;   // rgb: E_b (W/m², before ρ/π), already × k²
layout(location = 1) out vec4 oResidual;  // rgb: E_r
layout(location = 2) out vec4 oEmitter;   // rgb: the part of E_b from emitter VPLs (direct light from emitters)

// Receivers nearer to a VPL than √this get nothing from it (m²); ManyLightMath.h kVplMinDistance2.
const float ML_VPL_MIN_DISTANCE2 = 1e-10;

void main() {
  ivec2 pixel = ivec2(gl_FragCoord.xy);
  vec4 position = texelFetch(uPosition, pixel, 0);
  oBounded = vec4(0.0, 0.0, 0.0, 1.0);
  oResidual = vec4(0.0, 0.0, 0.0, 1.0);
  oEmitter = vec4(0.0, 0.0, 0.0, 1.0);
  if (position.w == 0.0) return;
  vec3 x = position.xyz;
  vec3 nx = texelFetch(uNormal, pixel, 0).xyz;
  int k = uInterleave;
  int subset = (pixel.x % k) + k * (pixel.y % k);
  vec3 bounded = vec3(0.0), residual = vec3(0.0), emitter = vec3(0.0);
  for (int i = subset; i < uCount; i += k * k) {
    VplGpu vpl = uVpls[i];
    if (vpl.positionBounce.w == 0.0) continue;
    vec3 d = vpl.positionBounce.xyz - x;
    float d2 = dot(d, d);
    if (!(d2 > ML_VPL_MIN_DISTANCE2)) continue;
    vec3 wi = d * inversesqrt(d2);
    float cosX = dot(nx, wi);
    if (cosX <= 0.0) continue;
    // Surface VPL: e = Φ/π, kernel G = cos θ_x cos θ_i / d² (the bound applies to G). Medium VPL: e = Φ p(θ_i)
    // cos θ_x, kernel 1/d² (cosine and phase outside the bound).
    float kernel;
    vec3 e;
    if (vplInMedium(vpl)) {
      float intensity = mediumVplIntensity(vpl, -wi);
      if (intensity <= 0.0) continue;
      kernel = 1.0 / d2;
      e = vpl.flux.rgb * (intensity * cosX);
    } else {
      float cosY = -dot(vpl.normal.xyz, wi);
      if (cosY <= 0.0) continue;
      kernel = cosX * cosY / d2;
      e = vpl.flux.rgb * ML_INV_PI;
    }
    float v = vplVisibility(i, vpl, x, nx);
    if (v <= 0.0) continue;
    e *= v * vplTransmittance(i, vpl, x);
    vec3 b = e * (uBound < 0.0 ? kernel : min(kernel, uBound));
    if (vpl.flux.a == ML_VPL_EMITTER_TAG) {
      emitter += b;
    } else {
      bounded += b;
    }
    if (uBound >= 0.0) residual += e * max(kernel - uBound, 0.0);
  }
  float scale = float(k * k);
  oBounded = vec4(bounded * scale, 1.0);
  oResidual = vec4(residual * scale, 1.0);
  oEmitter = vec4(emitter * scale, 1.0);
}
