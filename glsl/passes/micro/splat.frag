#version 450 core
// Micro-rendering [REGSKD10], the cut traversal as fragment work (micro.traversal fragment): each VPL owns
// uRowsPerVpl rows of uGridColumns fragments, one per subtree root (root r at column r mod uGridColumns of its row
// r / uGridColumns); the fragment walks that subtree of the point hierarchy from the VPL, as splat.comp's invocation
// (r, v) does, and splats into the VPL's paraboloid tile by atomicMin on the depth's float bits. It writes no colour
// (colour writes are off; the grid's target only sizes the rasterisation).
#include "common/micro_traverse.glsl"
#include "common/vpls.glsl"

layout(std430, binding = ML_BINDING_ISM_DEPTH_BITS) buffer IsmDepthBits { uint uDepthBits[]; };

uniform int uRoots;        // subtree roots in uFrontier
uniform int uGridColumns;  // fragments a row
uniform int uRowsPerVpl;   // rows a VPL
uniform int uVplOffset;    // VPL of the grid's first rows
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
  int row = int(gl_FragCoord.y);
  int root = row % uRowsPerVpl * uGridColumns + int(gl_FragCoord.x);
  int vplIndex = uVplOffset + row / uRowsPerVpl;
  if (root >= uRoots) return;
  VplGpu vpl = uVpls[vplIndex];
  if (vpl.positionBounce.w == 0.0) return;
  gOrigin = ismTileOrigin(vplIndex, uColumns, uTile);
  microTraverse(uFrontier[root], vpl.positionBounce.xyz, vpl.normal.xyz, uTile, uFar, uCut, uint(vplIndex));
}
