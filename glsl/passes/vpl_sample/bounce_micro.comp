#version 450 core
// Micro-rendered reflective shadow map (vpl_sample.bounce_visibility = micro): the source VPL's paraboloid map made
// by micro-rendering's cut traversal (common/micro_traverse.glsl) instead of rasterising the triangles. Invocation
// (r, s) walks subtree root r for source s (all sources in one dispatch, so the subtrees' uneven work spreads). Pass 0 keeps each texel's nearest distance (atomicMin on the float bits); pass 1 walks the
// same cut again and, where a splat is that nearest distance, keeps the smallest node index (atomicMin: the same
// winner whatever the order), so bounce_micro.frag knows which node each texel sees. CPU twin:
// engine/passes/micro/MicroMath.h (splatVpl with onWrite).
// Flat nodes are splatted as the rectangles that hold their surfaces: a disc overhangs where a surface ends (the
// box's open front), and in an RSM that overhang reflects light nothing reflects.
#define ML_MICRO_NODE_RECTS
#include "common/micro_traverse.glsl"
#include "common/vpls.glsl"
#include "passes/vpl_sample/source.glsl"

layout(local_size_x = ML_MICRO_GROUP) in;
layout(std430, binding = ML_BINDING_ISM_DEPTH_BITS) buffer BounceDepthBits { uint uDepthBits[]; };
layout(std430, binding = ML_BINDING_BOUNCE_MICRO_NODES) buffer BounceNodes { uint uNodeOf[]; };

// Source s's VPL: sources spread evenly, uSourceList[s]; shared sources (uSourceShare ≥ 0), uSourceVpl + the
// slot of the source table's entry s.
layout(std430, binding = ML_BINDING_BOUNCE_SOURCE_LIST) readonly buffer BounceSourceList { int uSourceList[]; };

uniform int uRoots;   // subtree roots in uFrontier
uniform int uTile;    // texels a side (vpl_sample.bounce_resolution)
uniform float uFar;   // m
uniform float uCut;   // vpl_sample.bounce_cut
uniform int uPass;    // 0: nearest distance, 1: the node that has it

int gLayer;  // the source's layer

void microWrite(ivec2 q, float depth, uint node) {
  uint i = uint(gLayer * uTile * uTile + q.y * uTile + q.x);
  uint bits = floatBitsToUint(depth);
  if (uPass == 0)
    atomicMin(uDepthBits[i], bits);
  else if (uDepthBits[i] == bits)
    atomicMin(uNodeOf[i], node);
}

void main() {
  int root = int(gl_GlobalInvocationID.x);
  if (root >= uRoots) return;
  gLayer = int(gl_WorkGroupID.y);
  int source = uSourceShare >= 0 ? uSourceVpl + uSources[gLayer].slot : uSourceList[gLayer];
  VplGpu vpl = uVpls[source];
  if (vpl.positionBounce.w == 0.0) return;
  microTraverse(uFrontier[root], vpl.positionBounce.xyz, vpl.normal.xyz, uTile, uFar, uCut, uint(source));
}
