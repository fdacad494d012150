#pragma once
// Micro-rendering [REGSKD10], what the traversal's two stages share (splat.comp, splat.frag): subtree root r walked
// from VPL v (common/micro_traverse.glsl), splatting into the VPL's paraboloid tile by atomicMin on the depth's float
// bits, as ism's compute splat. CPU twin: engine/passes/micro/MicroMath.h.
#include "common/micro_traverse.glsl"
#include "common/vpls.glsl"

layout(std430, binding = ML_BINDING_ISM_DEPTH_BITS) buffer IsmDepthBits { uint uDepthBits[]; };

uniform int uRoots;       // subtree roots in uFrontier
uniform int uTile;        // texels a tile side
uniform int uColumns;     // tiles per atlas row
uniform int uAtlasWidth;  // texels
uniform float uFar;       // m
uniform float uCut;       // largest projected size (texels) of an inner node splatted as one point

ivec2 gOrigin;  // the VPL's tile in the atlas

void microWrite(ivec2 q, float depth, uint node) {
  atomicMin(uDepthBits[(gOrigin.y + q.y) * uAtlasWidth + gOrigin.x + q.x],
            floatBitsToUint(min(depth, float(ML_ISM_EMPTY_DEPTH))));
}

// Subtree root `root` of the frontier from VPL `vplIndex` (nothing for a root past the frontier or an unused slot).
void microSplatRoot(int root, int vplIndex) {
  if (root >= uRoots) return;
  VplGpu vpl = uVpls[vplIndex];
  if (vpl.positionBounce.w == 0.0) return;
  gOrigin = ismTileOrigin(vplIndex, uColumns, uTile);
  microTraverse(uFrontier[root], vpl.positionBounce.xyz, vpl.normal.xyz, uTile, uFar, uCut, uint(vplIndex));
}
