#pragma once
// The point hierarchy of micro-rendering (PointHierarchy) on the GPU, as common/micro_traverse.glsl reads it: nodes,
// subtree roots and leaf sub-triangles, and, for micro-rendered RSMs, each node's albedo (the area-weighted mean of
// its surfaces' material albedo, two packHalf2x16 words: rg, b). Used by the micro pass (shadow maps) and by
// vpl_sample (bounce_visibility = micro); each keeps its own.
#include <string>
#include <vector>

#include "gl/Resources.h"
#include "passes/micro/PointHierarchy.h"
#include "scene/Scene.h"

namespace ml {

class MicroHierarchyGpu {
 public:
  // Builds (and uploads) the hierarchy of `scene` with leaves of `leafSize` m and `roots` subtree roots, unless it
  // holds that one already; `who` names the pass in the log. Returns true when it built.
  bool ensure(const Scene& scene, float leafSize, int roots, const std::string& who);
  // The same triangles at new vertex positions (moved objects): refitted, not rebuilt.
  void refit(const TriangleSoup& moved);
  // Nodes, frontier and triangles at ML_BINDING_MICRO_NODES / _FRONTIER / _TRIANGLES.
  void bind() const;
  // The nodes' albedo at `binding` (built on first use, after each build and refit).
  void bindAlbedo(unsigned binding);
  // Forget the hierarchy (the scene's objects changed so ensure() rebuilds).
  void invalidate() { mScene = nullptr; }

  const PointHierarchy& hierarchy() const { return mHierarchy; }
  bool built() const { return mScene != nullptr; }
  int roots() const { return int(mHierarchy.frontier().size()); }

 private:
  void upload();
  PointHierarchy mHierarchy;
  gl::Buffer mNodes, mFrontier, mTriangles, mAlbedo;
  std::vector<glm::vec3> mTriangleAlbedo;  // per triangle of the soup
  bool mAlbedoCurrent = false;
  const Scene* mScene = nullptr;
  float mLeafSize = -1.0f;
  int mRoots = 0;
};

}  // namespace ml
