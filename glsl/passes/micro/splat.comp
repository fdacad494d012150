#version 450 core
// Micro-rendering [REGSKD10], the cut traversal: invocation (r, vpl) walks subtree root r of the point hierarchy
// (shared/Micro.h, depth first with skip indices, so no stack) from the VPL and splats into the VPL's paraboloid
// tile by atomicMin on the depth's float bits, as ism's compute splat: a sphere wholly below the VPL's surface is
// skipped with its subtree; an inner node spanning at most uCut texels at its nearest distance is one point at its
// centre; a leaf disc covers its centre texel and every texel whose centre ray meets it (depth along that ray).
// CPU twin: engine/passes/micro/MicroMath.h.
#include "common/ism.glsl"
#include "common/vpls.glsl"
#include "shared/Micro.h"

layout(local_size_x = ML_MICRO_GROUP) in;
layout(std430, binding = ML_BINDING_MICRO_NODES) readonly buffer MicroNodes { MicroNodeGpu uNodes[]; };
layout(std430, binding = ML_BINDING_MICRO_FRONTIER) readonly buffer MicroFrontier { uint uFrontier[]; };
layout(std430, binding = ML_BINDING_ISM_DEPTH_BITS) buffer IsmDepthBits { uint uDepthBits[]; };

uniform int uRoots;       // subtree roots in uFrontier
uniform int uTile;        // texels a tile side
uniform int uColumns;     // tiles per atlas row
uniform int uAtlasWidth;  // texels
uniform float uFar;       // m
uniform float uCut;       // largest projected size (texels) of an inner node splatted as one point

ivec2 gOrigin;

void splat(ivec2 q, float depth) {
  atomicMin(uDepthBits[(gOrigin.y + q.y) * uAtlasWidth + gOrigin.x + q.x],
            floatBitsToUint(min(depth, float(ML_ISM_EMPTY_DEPTH))));
}

void splatDisc(vec3 c, float dist, float r, vec3 nl) {
  ivec2 centre = ismTexel(c, uTile);
  splat(centre, dist / uFar);
  vec2 uv = paraboloidFromDirection(c / dist);
  float rho = r / ismTexelFootprint(dist, uv, uTile);
  if (!(rho > 0.5)) return;
  int e = min(int(floor(rho + 0.5)), ML_MICRO_MAX_SPLAT_RADIUS);
  float plane = dot(c, nl);
  for (int dy = -e; dy <= e; ++dy)
    for (int dx = -e; dx <= e; ++dx) {
      ivec2 q = centre + ivec2(dx, dy);
      if ((dx == 0 && dy == 0) || q.x < 0 || q.y < 0 || q.x >= uTile || q.y >= uTile) continue;
      vec2 quv = (vec2(q) + 0.5) / float(uTile) * 2.0 - 1.0;
      if (dot(quv, quv) > 1.0) continue;
      vec3 dir = directionFromParaboloid(quv);
      float denom = dot(dir, nl);
      if (!(abs(denom) > 1e-6)) continue;
      float t = plane / denom;
      if (!(t > 0.0)) continue;
      vec3 p = dir * t - c;
      if (dot(p, p) > r * r) continue;
      splat(q, t / uFar);
    }
}

void main() {
  int root = int(gl_GlobalInvocationID.x);
  int vplIndex = int(gl_WorkGroupID.y);
  if (root >= uRoots) return;
  VplGpu vpl = uVpls[vplIndex];
  if (vpl.positionBounce.w == 0.0) return;
  vec3 y = vpl.positionBounce.xyz, n = vpl.normal.xyz, t, b;
  orthonormalFrame(n, t, b);
  gOrigin = ismTileOrigin(vplIndex, uColumns, uTile);
  uint i = uFrontier[root];
  uint end = floatBitsToUint(uNodes[i].normalSkip.w);
  while (i < end) {
    MicroNodeGpu node = uNodes[i];
    uint skip = floatBitsToUint(node.normalSkip.w);
    vec3 c = toFrame(node.sphere.xyz - y, t, b, n);
    float r = node.sphere.w;
    if (c.z < -r) {
      i = skip;
      continue;
    }
    float dist = length(c);
    if (skip == i + 1u) {
      if (c.z > ML_MICRO_MIN_ELEVATION * dist && dist > 0.0) splatDisc(c, dist, r, toFrame(node.normalSkip.xyz, t, b, n));
      i = skip;
      continue;
    }
    if (dist > r) {
      vec2 uv = paraboloidFromDirection(c / dist);
      if (2.0 * r / ismTexelFootprint(dist - r, uv, uTile) <= uCut) {
        if (c.z > ML_MICRO_MIN_ELEVATION * dist) splat(ismTexel(c, uTile), dist / uFar);
        i = skip;
        continue;
      }
    }
    i += 1u;
  }
}
