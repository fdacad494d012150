#pragma once
// VPL visibility V(x, y_i) as every VPL gather sees it (vpl_gather.visibility): the exact hemicube maps of
// shadow_exact, the imperfect paraboloid maps of ism, or none. Receivers on surfaces pass their normal; receivers
// in the medium pass the unit direction toward the VPL (the normal offset then moves them toward it). The
// uniforms are set by passes/common/VplVisibility.h.
#include "common/ism.glsl"
#include "common/math.glsl"
#include "common/pcf.glsl"
#include "common/vpl_shadow.glsl"
#include "common/vpls.glsl"
#include "shared/Bindings.h"

layout(binding = ML_UNIT_VPL_SHADOW) uniform sampler2D uShadowAtlas;
layout(binding = ML_UNIT_ISM_ATLAS) uniform sampler2D uIsmAtlas;

uniform int uVisibility;      // 0: none (V = 1), 1: exact (shadow_exact atlas), 2: ism (ism atlas)
uniform int uShadowResolution;
uniform int uAtlasColumns;
uniform float uShadowFar;     // m: atlas texels hold distance / this
uniform float uVplShadowBias;  // m
uniform float uNormalOffset;  // texel footprints
uniform int uIsmTile;         // texels a paraboloid tile side
uniform int uIsmColumns;      // tiles per ism atlas row
uniform float uIsmFar;        // m: ism texels hold distance / this
uniform float uIsmDepthBias;  // paraboloid texel footprints
uniform float uIsmNormalOffset;  // paraboloid texel footprints

float exactVisibility(int index, VplGpu vpl, vec3 x, vec3 nx) {
  vec3 y = vpl.positionBounce.xyz, n = vpl.normal.xyz, t, b;
  orthonormalFrame(n, t, b);
  float dist = length(x - y);
  // A hemicube face spans 2·c across at depth c, so a texel covers about 2·dist/R metres at the receiver.
  float footprint = 2.0 * dist / float(uShadowResolution);
  vec3 q = x + nx * (uNormalOffset * footprint);
  vec3 local = toFrame(q - y, t, b, n);
  local.z = max(local.z, 0.0);
  int face = hemicubeFace(local);
  vec3 f = hemicubeFaceCoordinates(face, local);
  if (f.z <= 0.0) return 1.0;
  vec2 texel = (f.xy / f.z * 0.5 + 0.5) * float(uShadowResolution) - 0.5;
  ivec2 origin = shadowTileOrigin(index * ML_VPL_SHADOW_FACES + face, uAtlasColumns, uShadowResolution);
  return pcf2x2(uShadowAtlas, origin, texel, uShadowResolution, uShadowFar, length(q - y) - uVplShadowBias);
}

// V of VPL slot `index` at receiver x with normal (or toward-the-VPL direction) nx.
float vplVisibility(int index, VplGpu vpl, vec3 x, vec3 nx) {
  if (uVisibility == 1) return exactVisibility(index, vpl, x, nx);
  if (uVisibility == 2)
    return ismVisibility(uIsmAtlas, index, vpl.positionBounce.xyz, vpl.normal.xyz, x, nx, uIsmTile, uIsmColumns,
                         uIsmFar, uIsmDepthBias, uIsmNormalOffset);
  return 1.0;
}
