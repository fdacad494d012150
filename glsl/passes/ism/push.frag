#version 450 core
// Push: level l filled from its pulled values and the filled level l+1. A valid texel keeps its value; a hole
// takes the bilinear interpolation of the four nearest coarser texels of its own tile (clamped at the tile's
// border, so no two tiles mix), among those within the depth interval of the nearest (a far coarse value does not
// overwrite a near surface's fill). Empty tiles stay empty (weight 0, depth ML_ISM_EMPTY_DEPTH). The second channel
// of a filled level is the value's footprint in this level's texels: 1 where it was pulled here, twice the largest
// footprint of the coarse texels it came from in a hole (the lookup scales its depth bias by it: a value averaged
// over a wide footprint is uncertain by as much, and on a surface seen at a grazing angle that is a lot of depth).
#include "passes/ism/pull_push.glsl"
#include "shared/Bindings.h"

layout(binding = ML_UNIT_SOURCE) uniform sampler2D uPulled;  // level l as pulled (level 0: the raw splat)
uniform int uPulledIsDepth; // 1 at level 0
layout(binding = ML_UNIT_SOURCE_2) uniform sampler2D uCoarse;  // level l+1, filled
uniform int uTile;          // tile size at level l (texels)
layout(location = 0) out vec4 oLevel;  // rg: depth, footprint (texels of this level; 0: empty)

void main() {
  ivec2 p = ivec2(gl_FragCoord.xy);
  vec2 own = levelTexel(uPulled, p, uPulledIsDepth != 0);
  if (own.y > 0.0) {
    oLevel = vec4(own.x, 1.0, 0.0, 1.0);
    return;
  }
  int coarseTile = max(1, uTile / 2);
  ivec2 coarseOrigin = (p / uTile) * coarseTile;
  vec2 c = (vec2(p % uTile) + 0.5) * 0.5 - 0.5;
  ivec2 base = ivec2(floor(c));
  vec2 f = c - vec2(base);
  vec4 d, w, footprint;
  for (int k = 0; k < 4; ++k) {
    ivec2 o = ivec2(k & 1, k >> 1);
    ivec2 t = clamp(base + o, ivec2(0), ivec2(coarseTile - 1));
    vec2 v = texelFetch(uCoarse, coarseOrigin + t, 0).rg;
    float bilinear = (o.x == 1 ? f.x : 1.0 - f.x) * (o.y == 1 ? f.y : 1.0 - f.y);
    d[k] = v.x;
    w[k] = v.y > 0.0 ? bilinear : 0.0;
    footprint[k] = v.y;
  }
  vec2 r = nearestClusterAverage(d, w);
  oLevel = vec4(r.x, r.y > 0.0 ? 2.0 * clusterFootprint(d, w, footprint) : 0.0, 0.0, 1.0);
}
