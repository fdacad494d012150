#pragma once
// The point hierarchy of micro-rendering [REGSKD10] (engine/README.md, Formulas): every triangle cut into
// sub-triangles no longer than `leafSize` metres a side, each a leaf disc (its centroid, the triangle's normal, the
// radius of the smallest disc about the centroid holding its three corners, so the discs cover every surface without
// holes); a binary tree over the leaves by median splits along the widest axis, each inner node a bounding sphere
// of its children; stored depth first, so a node's first child is the next node and `skip` is the node after its
// subtree (a leaf: skip = its index + 1). Leaves remember (triangle, sub-triangle corners in barycentrics), so
// refit() follows moving geometry without rebuilding the tree. `frontier` lists subtree roots of about equal size
// that cover every leaf once: the GPU traverses one per invocation.
#include <cstdint>
#include <vector>

#include <glm/glm.hpp>

#include "passes/ism/IsmPointSet.h"

namespace ml {

struct MicroNode {
  glm::vec3 center{0.0f};
  float radius = 0.0f;    // bounding sphere (inner) or disc radius (leaf)
  glm::vec3 normal{0.0f}; // leaf: the disc's unit normal; inner: zero
  uint32_t skip = 0;      // index of the node after this subtree
  bool leaf(uint32_t index) const { return skip == index + 1; }
};

// Where a leaf came from: triangle and its sub-triangle's corners as barycentric (u, v) of the triangle.
struct MicroLeafSource {
  uint32_t triangle = 0;
  glm::vec2 corners[3];
};

// Most leaves a hierarchy holds: above this the leaf size grows until it fits (32 bytes of GPU node each, two nodes
// a leaf).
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
  size_t leafCount() const { return mSources.size(); }
  float leafSize() const { return mLeafSize; }  // as used (≥ the one asked)

 private:
  void fitSpheres();
  std::vector<MicroNode> mNodes;
  std::vector<uint32_t> mFrontier;
  std::vector<MicroLeafSource> mSources;
  std::vector<uint32_t> mLeafNode;   // node index of leaf k
  float mLeafSize = 0.0f;
};

}  // namespace ml
