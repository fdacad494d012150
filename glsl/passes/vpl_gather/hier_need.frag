#version 450 core
// Which texels of level l the gather shades: a smooth texel (a pixel, at level 0) is needed when a pixel shaded at
// level l (its block at l is smooth, its block at l+1 is not final: not smooth or split by hier_split.frag; or l is
// the top) lies within uRadius texels: 1 for
// the bilinear upsampling at l >= 1, 0 at level 0, plus k/2 for interleaved sampling's blur.
#include "passes/vpl_gather/hierarchy.glsl"

layout(binding = ML_UNIT_GATHER_SMOOTH) uniform sampler2D uSmooth;
layout(binding = ML_UNIT_GATHER_FINAL) uniform sampler2D uFinal;  // level l+1, after its refinement
uniform int uLevel;
uniform int uTop;
uniform int uRadius;

layout(location = 0) out vec4 oNeed;

bool shadedHere(ivec2 u) {
  if (any(lessThan(u, ivec2(0))) || pixelsInBlock(u, uLevel) == 0) return false;
  if (texelFetch(uSmooth, u, uLevel).r < 0.5) return false;
  return uLevel == uTop || texelFetch(uFinal, u >> 1, uLevel + 1).r < 0.5;
}

void main() {
  ivec2 t = ivec2(gl_FragCoord.xy);
  oNeed = vec4(0.0);
  if (texelFetch(uSmooth, t, uLevel).r < 0.5) return;
  for (int dy = -uRadius; dy <= uRadius; ++dy) {
    for (int dx = -uRadius; dx <= uRadius; ++dx) {
      if (shadedHere(t + ivec2(dx, dy))) {
        oNeed = vec4(1.0, 0.0, 0.0, 1.0);
        return;
      }
    }
  }
}
