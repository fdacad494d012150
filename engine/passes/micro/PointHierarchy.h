#pragma once
// The point hierarchy of micro-rendering [REGSKD10] (engine/README.md, Formulas): every triangle cut into
// sub-triangles no longer than `leafSize` metres a side, each a leaf (its corners, and a sphere about its centroid
// holding them, so the leaves cover every surface without holes or overlap); a binary tree over the leaves by median splits along the widest axis, each inner node a bounding sphere
// of its children; stored depth first, so a node's first child is the next node and `skip` is the node after its
// subtree (a leaf: skip = its index + 1). Leaves remember (triangle, sub-triangle corners in barycentrics), so
// refit() follows moving geometry without rebuilding the tree. `frontier` lists subtree roots of about equal size
// that cover every leaf once: the GPU traverses one per invocation.
#include <cmath>
#include <algorithm>
#include <cstdint>
#include <utility>
#include <vector>

#include <glm/glm.hpp>

#include "passes/ism/IsmPointSet.h"

namespace ml {

namespace micro {
struct Frame {
  glm::vec3 t, b, n;
  glm::vec3 local(const glm::vec3& v) const { return {glm::dot(v, t), glm::dot(v, b), glm::dot(v, n)}; }
};

// glsl/common/frame.glsl's orthonormalFrame, in float.
inline Frame frameOf(const glm::vec3& n) {
  const float s = n.z >= 0.0f ? 1.0f : -1.0f;
  const float a = -1.0f / (s + n.z);
  const float c = n.x * n.y * a;
  return {glm::vec3(1.0f + s * n.x * n.x * a, s * c, -s * n.x), glm::vec3(c, s + n.y * n.y * a, -n.y), n};
}


// The frame of a thick node's box: axis a, tangent = frameOf(a).t rotated by angle · π/128 about a (7 bits), bitangent
// a × tangent (glsl/common/micro_traverse.glsl decodes the same).
inline void boxFrame(const glm::vec3& a, uint32_t angle, glm::vec3& t, glm::vec3& b) {
  const Frame f = frameOf(a);
  const float theta = float(angle) * (3.14159265f / 128.0f);
  t = std::cos(theta) * f.t + std::sin(theta) * f.b;
  b = glm::cross(a, t);
}

// Möller–Trumbore from the origin along dir (the triangle's corners relative to the ray's origin): the hit's
// distance t > 0, or −1 (glsl/common/micro_traverse.glsl's microRayTriangle).
inline float rayTriangle(const glm::vec3& dir, const glm::vec3& a, const glm::vec3& b, const glm::vec3& c) {
  const glm::vec3 e1 = b - a, e2 = c - a, p = glm::cross(dir, e2);
  const float det = glm::dot(e1, p);
  if (!(std::abs(det) > 1e-30f)) return -1.0f;
  const float inv = 1.0f / det;
  const glm::vec3 s = -a;
  const float u = glm::dot(s, p) * inv;
  if (u < 0.0f || u > 1.0f) return -1.0f;
  const glm::vec3 q = glm::cross(s, e1);
  const float v = glm::dot(dir, q) * inv;
  if (v < 0.0f || u + v > 1.0f) return -1.0f;
  return glm::dot(e2, q) * inv;
}

// Where the ray from o along d (both in the box's frame) enters the box |x| <= e (slabs), if in front of o; else −1
// (the GLSL of micro_traverse.glsl does the same).
inline float rayBoxEnter(const glm::vec3& o, const glm::vec3& d, const glm::vec3& e) {
  const glm::vec3 inv = 1.0f / d;
  const glm::vec3 t0 = (-e - o) * inv, t1 = (e - o) * inv;
  const glm::vec3 lo = glm::min(t0, t1), hi = glm::max(t0, t1);
  const float enter = std::max(std::max(lo.x, lo.y), lo.z), leave = std::min(std::min(hi.x, hi.y), hi.z);
  return enter <= leave && enter > 0.0f ? enter : -1.0f;
}
}  // namespace micro

inline constexpr uint32_t kMicroInner = 0xFFFFFFFFu;  // MicroNode::leafIndex of an inner node (ML_MICRO_INNER)

// A node bounds its surfaces twice: a sphere (centre, radius) and a slab about the centre's plane with the
// surfaces' area-weighted mean normal, |(x − centre) · normal| <= thickness for every x in them (a flat cluster has
// thickness 0: splatted as the disc of the sphere's radius in that plane).
struct MicroNode {
  glm::vec3 center{0.0f};
  float radius = 0.0f;               // bounding sphere: of the children (inner), of the sub-triangle (leaf)
  uint32_t leafIndex = kMicroInner;  // leaf: its sub-triangle in triangles()
  uint32_t normal = 0;               // unit mean normal, octahedral, two snorm16 (packOctahedral)
  float thickness = 0.0f;            // half-thickness of the slab (m)
  uint32_t skip = 0;                 // index of the node after this subtree
  bool leaf(uint32_t index) const { return skip == index + 1; }
  // An inner node whose slab is wider than ML_MICRO_FLAT of its radius (splatted as a sphere or box, not a disc).
  bool thick(uint32_t index) const;
};

// Unit vector <-> octahedral map in two snorm16 (GLSL packSnorm2x16 / unpackSnorm2x16 bit for bit); the zero vector
// packs to (0, 0, 1).
uint32_t packOctahedral(const glm::vec3& n);
glm::vec3 unpackOctahedral(uint32_t bits);

// The rectangle in a node's plane that holds its surfaces: unit tangent t ⊥ the node's (unpacked) normal n, and
// half-extents along t, n × t and n; every leaf corner x has |(x − centre)·t| <= halfU, |(x − centre)·(n × t)| <= halfV
// and |(x − centre)·n| <= halfW.
// A flat node's surfaces lie in this rectangle (within the slab), which is tighter than its sphere's disc where the
// surfaces end (a wall's edge).
// A thick node's box may take another frame: axis (instead of n) and the tangent micro::boxFrame(axis, angle) gives,
// whichever of the node's normal and its first leaf's normal holds the leaves in the smaller box.
struct MicroNodeRect {
  glm::vec3 axis{0.0f, 0.0f, 1.0f};     // n for a flat node
  glm::vec3 tangent{1.0f, 0.0f, 0.0f};  // ⊥ axis
  uint32_t angle = 0;                   // thick node: tangent = boxFrame(axis, angle).t
  float halfU = 0.0f, halfV = 0.0f;
  float halfW = 0.0f;  // |(x − centre)·axis| <= halfW: the leaves' own slab (MicroNode::thickness bounds the children's)
};

// Where a leaf came from: triangle and its sub-triangle's corners as barycentric (u, v) of the triangle.
struct MicroLeafSource {
  uint32_t triangle = 0;
  glm::vec2 corners[3];
};

// Most leaves a hierarchy holds: above this the leaf size grows until it fits (GPU memory: two 32-byte nodes and a
// 48-byte triangle a leaf, 448 MB at the cap).
inline constexpr size_t kMaxMicroLeaves = size_t(1) << 22;

class PointHierarchy {
 public:
  // Leaves no wider than leafSize metres (larger when more than kMaxMicroLeaves would be needed; see leafSize());
  // frontierSize: subtree roots wanted (at least 1).
  static PointHierarchy build(const TriangleSoup& soup, float leafSize, int frontierSize);
  // New vertex positions for the same triangles: leaves recomputed from their sources, spheres bottom up.
  void refit(const TriangleSoup& moved);

  const std::vector<MicroNode>& nodes() const { return mNodes; }
  const std::vector<uint32_t>& frontier() const { return mFrontier; }
  const std::vector<MicroLeafSource>& sources() const { return mSources; }  // in leaf order (depth first)
  // Leaf j's sub-triangle: corners 3j..3j+2 (w = 0), in leaf order; the GPU's triangle buffer.
  const std::vector<glm::vec4>& triangles() const { return mTriangles; }
  size_t leafCount() const { return mSources.size(); }
  // Per node, the area-weighted mean over its leaves of a value given per triangle of the soup (a leaf: its
  // triangle's value); zero for a node of zero area. E.g. the albedo a micro-rendered RSM gives a cut node.
  std::vector<glm::vec3> nodeMeans(const std::vector<glm::vec3>& perTriangle) const;
  // Per node, its rectangle (MicroNodeRect): the tangent along the longest edge of its first leaf (projected into the
  // node's plane), the extents over every leaf corner of its subtree.
  std::vector<MicroNodeRect> nodeRects() const;
  // Per node, how a thick one (slab wider than ML_MICRO_FLAT of its radius) is best splatted when cut: as its
  // sphere or as its box (`rects`: the rectangle × halfW), whichever more of the rays through it that also meet
  // its surfaces hit (box: true), and that fraction (its coverage: a cluster of chips with gaps between them covers
  // much less than its box). Measured with `rays` rays through each thick node (directions on a Fibonacci sphere,
  // offsets across the sphere's disc, traced against the node's leaves). Flat nodes and leaves: coverage 1.
  struct Coverage {
    float fraction = 1.0f;
    bool box = false;
  };
  std::vector<Coverage> nodeCoverage(const std::vector<MicroNodeRect>& rects, int rays) const;
  // The nearest leaf hit by the ray from o along unit d within the subtree of node `root` (the spheres prune):
  // (distance > minDistance, leaf node), or (−1, 0); anyHit: the first hit found instead of the nearest.
  std::pair<float, uint32_t> rayCast(const glm::vec3& o, const glm::vec3& d, uint32_t root = 0,
                                     float minDistance = 0.0f, bool anyHit = false) const;
  float leafSize() const { return mLeafSize; }  // as used (≥ the one asked)

 private:
  void fitBounds();
  std::vector<MicroNode> mNodes;
  std::vector<uint32_t> mFrontier;
  std::vector<MicroLeafSource> mSources;
  std::vector<uint32_t> mLeafNode;   // node index of leaf k
  std::vector<glm::vec4> mTriangles;
  float mLeafSize = 0.0f;
};

}  // namespace ml
