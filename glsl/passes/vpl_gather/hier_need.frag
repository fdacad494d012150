#version 450 core
// Which texels of level l the gather shades: a smooth texel (a pixel, at level 0) is needed when a pixel shaded at
// level l (its block at l is smooth, and its block is final at no coarser level: not smooth or split by
// hier_split.frag at each; or l is the top) lies within uRadius texels: 1 for
// the bilinear upsampling at l >= 1, 0 at level 0, plus k/2 for interleaved sampling's blur. A needed texel is
// appended to the level's work list (the gather then runs over the list, every fragment busy, instead of over the
// level with most fragments idle) and its place in the compact target is written here for hier_scatter.frag.
#include "common/compact.glsl"
#include "passes/vpl_gather/hierarchy.glsl"
#include "shared/Bindings.h"

layout(binding = ML_UNIT_GATHER_SMOOTH) uniform sampler2D uSmooth;
layout(binding = ML_UNIT_GATHER_FINAL) uniform sampler2D uFinal;  // level l+1, after its refinement
uniform int uLevel;
uniform int uTop;
uniform int uRadius;
uniform int uListWidth;  // width of the compact target

layout(std430, binding = ML_BINDING_GATHER_LIST) buffer GatherList {
  uint uListCount[ML_GATHER_LIST_LEVELS];
  uint uListEntries[];
};

layout(location = 0) out vec4 oNeed;  // rg: the texel's place in the compact target; r = -1: not shaded

bool shadedHere(ivec2 u) {
  if (any(lessThan(u, ivec2(0))) || pixelsInBlock(u, uLevel) == 0) return false;
  if (texelFetch(uSmooth, u, uLevel).r < 0.5) return false;
  // Not final at l+1, nor at any coarser level (a pixel takes its light from the coarsest final level).
  for (int m = uLevel + 1; m <= uTop; ++m)
    if (texelFetch(uFinal, u >> (m - uLevel), m).r > 0.5) return false;
  return true;
}

void main() {
  ivec2 t = ivec2(gl_FragCoord.xy);
  oNeed = vec4(-1.0, 0.0, 0.0, 1.0);
  if (texelFetch(uSmooth, t, uLevel).r < 0.5) return;
  bool needed = false;
  for (int dy = -uRadius; dy <= uRadius && !needed; ++dy)
    for (int dx = -uRadius; dx <= uRadius && !needed; ++dx) needed = shadedHere(t + ivec2(dx, dy));
  if (!needed) return;
  uint i = atomicAdd(uListCount[uLevel], 1u);
  uListEntries[i] = uint(t.x) | (uint(t.y) << 16);
  oNeed = vec4(vec2(compactPlace(i, uListWidth)), 0.0, 1.0);
}
