#version 450 core
// One coarser level of the radiance pyramid: the sum of the 2×2 children.
#include "shared/Ssbc.h"

layout(binding = ML_UNIT_SSBC_RADIANCE) uniform sampler2D uRadiance;
// The pass restricts the input's level range to the level below the one written, so lod 0 is that level.
layout(location = 0) out vec4 oRadiance;

void main() {
  ivec2 base = ivec2(gl_FragCoord.xy) * 2;
  vec4 sum = vec4(0.0);
  for (int i = 0; i < 4; ++i) sum += texelFetch(uRadiance, base + ivec2(i & 1, i >> 1), 0);
  oRadiance = sum;
}
