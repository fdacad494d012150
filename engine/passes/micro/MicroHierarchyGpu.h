#pragma once
// The point hierarchy of micro-rendering (PointHierarchy) on the GPU, as common/micro_traverse.glsl reads it: nodes,
// subtree roots and leaf sub-triangles, and, for micro-rendered RSMs, per node (shared/Micro.h):
// its albedo (the area-weighted mean of its surfaces' material albedo) and the rectangle in its plane that holds its
// surfaces (PointHierarchy::nodeRects). Used by the micro pass (shadow maps) and by vpl_sample
// (bounce_visibility = micro); each keeps its own.
#include <string>
#include <vector>

#include "gl/Resources.h"
#include "passes/micro/PointHierarchy.h"
#include "scene/Scene.h"

namespace ml {

// Per triangle of TriangleSoup::fromScene (meshes in order): its material's albedo (textures not averaged).
std::vector<glm::vec3> sceneTriangleAlbedo(const Scene& scene);

// Rays through each thick node that measure its coverage (PointHierarchy::nodeCoverage).
inline constexpr int kMicroCoverageRays = 64;

// Per node (shared/Micro.h): x = packUnorm4x8(albedo rgb, 0) | (splatted as its box) << 24; y = packHalf2x16(the
// box's half-extent along the normal, coverage); z = packOctahedral(rectangle tangent); w = packHalf2x16(half-extents
// along the tangent and normal × tangent); extents rounded up so that the box still holds every leaf.
std::vector<glm::uvec4> packBounceNodes(const PointHierarchy& h, const std::vector<glm::vec3>& triangleAlbedo);

class MicroHierarchyGpu {
 public:
  // Builds (and uploads) the hierarchy of `scene` with leaves of `leafSize` m and `roots` subtree roots, unless it
  // holds that one already; `who` names the pass in the log. Returns true when it built.
  bool ensure(const Scene& scene, float leafSize, int roots, const std::string& who);
  // The same triangles at new vertex positions (moved objects): refitted, not rebuilt.
  void refit(const TriangleSoup& moved);
  // Nodes, frontier and triangles at ML_BINDING_MICRO_NODES / _FRONTIER / _TRIANGLES.
  void bind() const;
  // The nodes' albedo and rectangles at ML_BINDING_MICRO_BOUNCE_NODES (built on first use, after each build and
  // refit).
  void bindBounceNodes();
  // What bindBounceNodes uploads: packBounceNodes of the hierarchy.
  const std::vector<glm::uvec4>& bounceNodes();

  const PointHierarchy& hierarchy() const { return mHierarchy; }
  bool built() const { return mScene != nullptr; }
  int roots() const { return int(mHierarchy.frontier().size()); }

 private:
  void upload();
  PointHierarchy mHierarchy;
  gl::Buffer mNodes, mFrontier, mTriangles, mBounceNodes;
  std::vector<glm::uvec4> mBouncePacked;
  std::vector<glm::vec3> mTriangleAlbedo;  // per triangle of the soup
  bool mBounceCurrent = false;
  const Scene* mScene = nullptr;
  float mLeafSize = -1.0f;
  int mRoots = 0;
};

}  // namespace ml
