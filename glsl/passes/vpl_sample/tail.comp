#version 450 core
// The infinite-bounce tail (engine/README.md, Formulas): the last bounce's VPLs stand for it and every bounce
// after it. Per channel r = Φ_B / Φ_{B−1} (the flux of the last bounce's VPLs over the previous one's), clamped
// to [0, uMaxRatio]; the last bounce's flux is multiplied by 1 / (1 − r), the sum of the geometric series
// Φ_B (1 + r + r² + …). One workgroup; the CPU twin is tailScale in ManyLightMath.h.
#define ML_VPLS_WRITABLE
#include "common/vpls.glsl"
#include "shared/Bindings.h"

layout(local_size_x = 256) in;
uniform int uPreviousFirst, uPreviousCount;  // the previous bounce's VPLs
uniform int uLastFirst, uLastCount;          // the last bounce's VPLs
uniform float uMaxRatio;

shared vec3 sPrevious[256];
shared vec3 sLast[256];

void main() {
  uint t = gl_LocalInvocationID.x;
  vec3 previous = vec3(0.0), last = vec3(0.0);
  for (int i = int(t); i < uPreviousCount; i += 256) previous += uVpls[uPreviousFirst + i].flux.rgb;
  for (int i = int(t); i < uLastCount; i += 256) last += uVpls[uLastFirst + i].flux.rgb;
  sPrevious[t] = previous;
  sLast[t] = last;
  barrier();
  for (uint stride = 128u; stride > 0u; stride >>= 1u) {
    if (t < stride) {
      sPrevious[t] += sPrevious[t + stride];
      sLast[t] += sLast[t + stride];
    }
    barrier();
  }
  vec3 p = sPrevious[0], l = sLast[0];
  vec3 scale = vec3(1.0);
  for (int c = 0; c < 3; ++c) {
    float r = p[c] > 0.0 ? clamp(l[c] / p[c], 0.0, uMaxRatio) : 0.0;
    scale[c] = 1.0 / (1.0 - r);
  }
  for (int i = int(t); i < uLastCount; i += 256) uVpls[uLastFirst + i].flux.rgb *= scale;
}
