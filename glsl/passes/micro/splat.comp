#version 450 core
// Micro-rendering [REGSKD10], the cut traversal: invocation (r, vpl) walks subtree root r of the point hierarchy
// (shared/Micro.h, depth first with skip indices, so no stack) from the VPL and splats into the VPL's paraboloid
// tile by atomicMin on the depth's float bits, as ism's compute splat: a sphere wholly below the VPL's surface is
// skipped with its subtree; an inner node spanning at most uCut texels at its nearest distance, or a leaf, is
// splatted: each texel near its centre whose centre ray hits it (a leaf's sub-triangle, a flat node's disc, a thick
// node's sphere) keeps the hit's distance. CPU twin: engine/passes/micro/MicroMath.h.
#include "common/micro.glsl"
#include "common/vpls.glsl"

layout(local_size_x = ML_MICRO_GROUP) in;
layout(std430, binding = ML_BINDING_MICRO_TRIANGLES) readonly buffer MicroTriangles { vec4 uTriangles[]; };
layout(std430, binding = ML_BINDING_ISM_DEPTH_BITS) buffer IsmDepthBits { uint uDepthBits[]; };

uniform int uRoots;       // subtree roots in uFrontier
uniform int uTile;        // texels a tile side
uniform int uColumns;     // tiles per atlas row
uniform int uAtlasWidth;  // texels
uniform float uFar;       // m
uniform float uCut;       // largest projected size (texels) of an inner node splatted as one point

void splat(ivec2 origin, ivec2 q, float depth) {
  atomicMin(uDepthBits[(origin.y + q.y) * uAtlasWidth + origin.x + q.x],
            floatBitsToUint(min(depth, float(ML_ISM_EMPTY_DEPTH))));
}

// Möller–Trumbore from the VPL (the frame's origin) along dir: the hit's distance t > 0, or −1.
float rayTriangle(vec3 dir, vec3 a, vec3 b, vec3 c) {
  vec3 e1 = b - a, e2 = c - a, p = cross(dir, e2);
  float det = dot(e1, p);
  if (!(abs(det) > 1e-30)) return -1.0;
  float inv = 1.0 / det;
  vec3 s = -a;
  float u = dot(s, p) * inv;
  if (u < 0.0 || u > 1.0) return -1.0;
  vec3 q = cross(s, e1);
  float v = dot(dir, q) * inv;
  if (v < 0.0 || u + v > 1.0) return -1.0;
  return dot(e2, q) * inv;
}

// Every texel near the node's centre whose centre ray hits it: a leaf's sub-triangle, a flat node's disc, a thicker
// node's sphere (at the ray's closest approach to its centre).
void splatNode(ivec2 origin, vec3 c, float dist, MicroNodeGpu node, bool leaf, vec3 y, vec3 t, vec3 b, vec3 n) {
  float r = node.sphere.w;
  vec2 uvc = paraboloidFromDirection(c / dist);
  vec2 fc = (uvc * 0.5 + 0.5) * float(uTile);  // the centre in texels
  float reach = min(r / ismTexelFootprint(dist, uvc, uTile) * float(ML_MICRO_WINDOW_MARGIN),
                    float(ML_MICRO_MAX_SPLAT_RADIUS));
  // Texels q whose centre q + 0.5 lies within reach of fc on both axes.
  ivec2 lo = max(ivec2(ceil(fc - 0.5 - reach)), ivec2(0));
  ivec2 hi = min(ivec2(floor(fc - 0.5 + reach)), ivec2(uTile - 1));
  vec3 p0 = vec3(0.0), p1 = vec3(0.0), p2 = vec3(0.0), nl = vec3(0.0);
  if (leaf) {
    uint k = node.links.x;
    p0 = toFrame(uTriangles[3u * k].xyz - y, t, b, n);
    p1 = toFrame(uTriangles[3u * k + 1u].xyz - y, t, b, n);
    p2 = toFrame(uTriangles[3u * k + 2u].xyz - y, t, b, n);
  } else {
    nl = toFrame(unpackOctahedral(node.links.y), t, b, n);
  }
  bool isFlat = uintBitsToFloat(node.links.z) <= float(ML_MICRO_FLAT) * r;
  for (int qy = lo.y; qy <= hi.y; ++qy)
    for (int qx = lo.x; qx <= hi.x; ++qx) {
      ivec2 q = ivec2(qx, qy);
      vec2 quv = (vec2(q) + 0.5) / float(uTile) * 2.0 - 1.0;
      if (dot(quv, quv) > 1.0) continue;
      vec3 dir = directionFromParaboloid(quv);
      float h = -1.0;
      if (leaf) {
        h = rayTriangle(dir, p0, p1, p2);
      } else if (isFlat) {
        float denom = dot(dir, nl);
        if (abs(denom) > 1e-6) {
          h = dot(c, nl) / denom;
          vec3 p = dir * h - c;
          if (dot(p, p) > r * r) h = -1.0;
        }
      } else {
        float along = dot(c, dir);
        if (dot(c, c) - along * along <= r * r) h = along;
      }
      if (h > 0.0) splat(origin, q, h / uFar);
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
  ivec2 origin = ismTileOrigin(vplIndex, uColumns, uTile);
  uint i = uFrontier[root];
  uint end = uNodes[i].links.w;
  while (i < end) {
    MicroNodeGpu node = uNodes[i];
    uint skip = node.links.w;
    vec3 c = toFrame(node.sphere.xyz - y, t, b, n);
    float r = node.sphere.w;
    float dist = length(c);
    if (microCulled(node, c, r, dist, n)) {
      i = skip;
      continue;
    }
    bool leaf = skip == i + 1u;
    bool cut = leaf;
    if (!leaf) cut = microSmall(c, r, dist, uTile, microCutFor(node, r, uCut));
    if (!cut) {
      i += 1u;
      continue;
    }
    i = skip;
    if (c.z > ML_MICRO_MIN_ELEVATION * dist && dist > 0.0) splatNode(origin, c, dist, node, leaf, y, t, b, n);
  }
}
