#version 450 core
// Pull: texel (x, y) of level l+1 from the 2×2 children (2x..2x+1, 2y..2y+1) of level l: the nearest surface's
// average over the valid children only. Tiles are powers of two wide, so all four children lie in the same tile.
#include "passes/ism/pull_push.glsl"
#include "shared/Bindings.h"

layout(binding = ML_UNIT_SOURCE) uniform sampler2D uFine;  // level l
uniform int uFineIsDepth; // 1: level 0, the raw splat (depth only)
layout(location = 0) out vec4 oLevel;  // rg: depth (distance / far), weight

void main() {
  ivec2 p = ivec2(gl_FragCoord.xy) * 2;
  vec4 d, w;
  for (int k = 0; k < 4; ++k) {
    vec2 v = levelTexel(uFine, p + ivec2(k & 1, k >> 1), uFineIsDepth != 0);
    d[k] = v.x;
    w[k] = v.y;
  }
  oLevel = vec4(nearestClusterAverage(d, w), 0.0, 1.0);
}
