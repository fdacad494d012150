#pragma once
// Micro-rendering's cut traversal [REGSKD10] (shared by the micro pass's splat and vpl_sample's micro-rendered
// bounce RSMs): subtree root `root` of the point hierarchy (shared/Micro.h, depth first with skip indices, so no
// stack) walked from a VPL at y with unit normal n into its `tile`-wide paraboloid map. A sphere wholly below the
// VPL's surface, or in its plane, is skipped with its subtree; an inner node spanning at most `cut` texels at its
// nearest distance (microCutFor: half as many for a thick one), or a leaf, is splatted: each texel near its centre
// whose centre ray hits it (a leaf's sub-triangle, a flat node's disc — its rectangle where the including shader
// defines ML_MICRO_NODE_RECTS —, a thick node's sphere) is handed to
// microWrite(texel, hit distance / far, node index), which the including shader defines. CPU twin:
// engine/passes/micro/MicroMath.h (splatVpl).
#include "common/hash.glsl"
#include "common/micro.glsl"

layout(std430, binding = ML_BINDING_MICRO_TRIANGLES) readonly buffer MicroTriangles { vec4 uTriangles[]; };
#ifdef ML_MICRO_NODE_RECTS
// Defined by a shader that splats flat nodes as their rectangles (shared/Micro.h, the bounce RSMs' node data).
layout(std430, binding = ML_BINDING_MICRO_BOUNCE_NODES) readonly buffer MicroBounceNodes { uvec4 uBounceNodes[]; };
#endif

// Defined by the including shader: texel q (0 .. tile − 1 on both axes) of the VPL's map sees node `node` at
// distance depth × far (depth > 0).
void microWrite(ivec2 q, float depth, uint node);

// Möller–Trumbore from the VPL (the frame's origin) along dir: the hit's distance t > 0, or −1.
float microRayTriangle(vec3 dir, vec3 a, vec3 b, vec3 c) {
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
void microSplatNode(uint index, vec3 c, float dist, MicroNodeGpu node, bool leaf, vec3 y, vec3 t, vec3 b, vec3 n,
                    int tile, float far, uint salt) {
  float r = node.sphere.w;
  vec2 uvc = paraboloidFromDirection(c / dist);
  vec2 fc = (uvc * 0.5 + 0.5) * float(tile);  // the centre in texels
  float reach = min(r / ismTexelFootprint(dist, uvc, tile) * float(ML_MICRO_WINDOW_MARGIN),
                    float(ML_MICRO_MAX_SPLAT_RADIUS));
  // Texels q whose centre q + 0.5 lies within reach of fc on both axes.
  ivec2 lo = max(ivec2(ceil(fc - 0.5 - reach)), ivec2(0));
  ivec2 hi = min(ivec2(floor(fc - 0.5 + reach)), ivec2(tile - 1));
  vec3 p0 = vec3(0.0), p1 = vec3(0.0), p2 = vec3(0.0), nl = vec3(0.0);
  if (leaf) {
    uint k = node.links.x;
    p0 = toFrame(uTriangles[3u * k].xyz - y, t, b, n);
    p1 = toFrame(uTriangles[3u * k + 1u].xyz - y, t, b, n);
    p2 = toFrame(uTriangles[3u * k + 2u].xyz - y, t, b, n);
  } else {
    nl = toFrame(unpackOctahedral(node.links.y), t, b, n);
  }
#ifdef ML_MICRO_NODE_RECTS
  uvec4 extra = uBounceNodes[index];
  vec3 ru = toFrame(unpackOctahedral(extra.z), t, b, n);
  vec3 rv = cross(nl, ru);
  vec2 halfExtent = unpackHalf2x16(extra.w);
  // A thick node's box: axis extra.z, tangent rotated by (extra.x >> 25) · π/128 (PointHierarchy.h, boxFrame).
  vec3 bw = vec3(0.0), bu = vec3(0.0), bv = vec3(0.0);
  if (!leaf && uintBitsToFloat(node.links.z) > float(ML_MICRO_FLAT) * r) {
    vec3 axis = unpackOctahedral(extra.z), t0, b0;
    orthonormalFrame(axis, t0, b0);
    float theta = float(extra.x >> 25) * (3.14159265 / 128.0);
    vec3 tangent = cos(theta) * t0 + sin(theta) * b0;
    bw = toFrame(axis, t, b, n);
    bu = toFrame(tangent, t, b, n);
    bv = toFrame(cross(axis, tangent), t, b, n);
  }
#endif
  bool isFlat = uintBitsToFloat(node.links.z) <= float(ML_MICRO_FLAT) * r;
  for (int qy = lo.y; qy <= hi.y; ++qy)
    for (int qx = lo.x; qx <= hi.x; ++qx) {
      ivec2 q = ivec2(qx, qy);
      vec2 quv = (vec2(q) + 0.5) / float(tile) * 2.0 - 1.0;
      if (dot(quv, quv) > 1.0) continue;
      vec3 dir = directionFromParaboloid(quv);
      float h = -1.0;
      if (leaf) {
        h = microRayTriangle(dir, p0, p1, p2);
      } else if (isFlat) {
        float denom = dot(dir, nl);
        if (abs(denom) > 1e-6) {
          h = dot(c, nl) / denom;
          vec3 p = dir * h - c;
#ifdef ML_MICRO_NODE_RECTS
          // The rectangle that holds the node's surfaces (in its plane), not the disc of its sphere.
          if (abs(dot(p, ru)) > halfExtent.x || abs(dot(p, rv)) > halfExtent.y) h = -1.0;
#else
          if (dot(p, p) > r * r) h = -1.0;
#endif
        }
      } else {
#ifdef ML_MICRO_NODE_RECTS
        if ((extra.x & (1u << 24)) != 0u) {
          // The box that holds the node's surfaces (its rectangle, and their slab along the normal): where the ray
          // enters it.
          vec3 o = vec3(-dot(c, bu), -dot(c, bv), -dot(c, bw));  // the VPL in the box's frame
          vec3 d = vec3(dot(dir, bu), dot(dir, bv), dot(dir, bw));
          vec3 e = vec3(halfExtent, unpackHalf2x16(extra.y).x);
          vec3 inv = 1.0 / d;
          vec3 t0 = (-e - o) * inv, t1 = (e - o) * inv;
          vec3 lo3 = min(t0, t1), hi3 = max(t0, t1);
          float enter = max(max(lo3.x, lo3.y), lo3.z), leave = min(min(hi3.x, hi3.y), hi3.z);
          if (enter <= leave && enter > 0.0) h = enter;
        } else {
          float along = dot(c, dir);
          if (dot(c, c) - along * along <= r * r) h = along;
        }
        // Kept with the probability that a ray through the shape meets the node's surfaces.
        if (h > 0.0 && float(pcgHash(index ^ pcgHash(uint(q.x) + pcgHash(uint(q.y) + salt))) >> 8) *
                               (1.0 / 16777216.0) >= unpackHalf2x16(extra.y).y)
          h = -1.0;
#else
        float along = dot(c, dir);
        if (dot(c, c) - along * along <= r * r) h = along;
#endif
      }
      if (h > 0.0) microWrite(q, h / far, index);
    }
}

// salt: decorrelates the coverage test (ML_MICRO_NODE_RECTS) between maps.
void microTraverse(uint root, vec3 y, vec3 n, int tile, float far, float cut, uint salt) {
  vec3 t, b;
  orthonormalFrame(n, t, b);
  uint i = root;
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
    bool isCut = leaf;
    if (!leaf) isCut = microSmall(c, r, dist, tile, microCutFor(node, r, cut));
    if (!isCut) {
      i += 1u;
      continue;
    }
    uint index = i;
    i = skip;
    if (c.z > ML_MICRO_MIN_ELEVATION * dist && dist > 0.0) microSplatNode(index, c, dist, node, leaf, y, t, b, n, tile, far, salt);
  }
}
