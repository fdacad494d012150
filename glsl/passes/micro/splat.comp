#version 450 core
// Micro-rendering [REGSKD10], the cut traversal: invocation (r, vpl) walks subtree root r of the point hierarchy
// from the VPL (common/micro_traverse.glsl) and splats into the VPL's paraboloid tile by atomicMin on the depth's
// float bits, as ism's compute splat. CPU twin: engine/passes/micro/MicroMath.h.
#include "common/micro_traverse.glsl"
#include "common/vpls.glsl"

layout(local_size_x = ML_MICRO_GROUP) in;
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

void main() {
  int root = int(gl_GlobalInvocationID.x);
  int vplIndex = int(gl_WorkGroupID.y);
  if (root >= uRoots) return;
  VplGpu vpl = uVpls[vplIndex];
  if (vpl.positionBounce.w == 0.0) return;
  gOrigin = ismTileOrigin(vplIndex, uColumns, uTile);
  microTraverse(uFrontier[root], vpl.positionBounce.xyz, vpl.normal.xyz, uTile, uFar, uCut, uint(vplIndex));
}
