#pragma once
// Light of the VPLs in-scattered at a point x of the medium toward −d (engine/README.md, Formulas), per unit σ_s:
//   S_b(x) = Σ_i Φ_i I_i(θ_i) p(θ_x) τ(y_i, x) V(y_i, x) min(1/d², b),   S_r(x): the same with max(1/d² − b, 0),
// I_i = cos θ_i / π for a surface VPL and p(θ_i) for a medium VPL slot. With interleaved sampling a pixel sums the
// slots i ≡ subset (mod stride) and scales by stride.
#include "common/vpl_light.glsl"
#include "common/vpl_visibility.glsl"

uniform int uCount;    // VPL slots in the list
uniform float uBound;  // b (1/m²); negative: no bound (b = ∞)

// Receivers nearer to a VPL than √this get nothing from it (m²); ManyLightMath.h kVplMinDistance2.
const float ML_MEDIA_VPL_MIN_DISTANCE2 = 1e-10;

void vplInScattered(vec3 x, vec3 d, int subset, int stride, out vec3 bounded, out vec3 residual) {
  bounded = vec3(0.0);
  residual = vec3(0.0);
  float g = uMedium.scaleGStep.y;
  for (int i = subset; i < uCount; i += stride) {
    VplGpu vpl = uVpls[i];
    if (vpl.positionBounce.w == 0.0) continue;
    vec3 dv = vpl.positionBounce.xyz - x;
    float d2 = dot(dv, dv);
    if (!(d2 > ML_MEDIA_VPL_MIN_DISTANCE2)) continue;
    vec3 wi = dv * inversesqrt(d2);
    float intensity = vplIntensity(vpl, -wi);
    if (intensity <= 0.0) continue;
    float v = vplVisibility(i, vpl, x, wi);
    if (v <= 0.0) continue;
    // The light travels along −wi and leaves x along −d: θ_x between them.
    vec3 e = vpl.flux.rgb * (intensity * hgPhase(dot(wi, d), g) * v * vplTransmittance(i, vpl, x));
    float kernel = 1.0 / d2;
    if (uBound < 0.0) {
      bounded += e * kernel;
    } else {
      bounded += e * min(kernel, uBound);
      residual += e * max(kernel - uBound, 0.0);
    }
  }
  bounded *= float(stride);
  residual *= float(stride);
}
