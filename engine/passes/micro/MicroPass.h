#pragma once
// micro: micro-rendering [REGSKD10] of every VPL's paraboloid depth map (engine/README.md, The frame as a graph):
// a point hierarchy over all surfaces (PointHierarchy: small sub-triangles that tile every triangle, bounding spheres
// above them) is cut per VPL where a node spans about one texel, and the cut splatted into an atlas with the ism pass's
// layout, then pull-push fills what is left; vpl_gather.visibility = micro looks it up with the ism lookup
// (glsl/common/ism.glsl). Reads vpl_sample.vpls; writes micro.atlas_raw and micro.atlas.
#include <memory>

#include "gl/Program.h"
#include "passes/Pass.h"
#include "passes/ism/IsmAtlas.h"
#include "passes/micro/MicroHierarchyGpu.h"

namespace ml {

class MicroPass final : public Pass {
 public:
  static PassDescriptor describe();
  static void registerSettings(PropertyRegistry& registry);
  MicroPass();
  void setup(const FrameContext& context) override;
  void execute(const FrameContext& context) override;
  bool reloadShaders() override;

  const ism::AtlasLayout& layout() const { return mAtlas.layout(); }
  const PointHierarchy& hierarchy() const { return mHierarchy.hierarchy(); }
  // New vertex positions for the same triangles (an animated scene): the hierarchy is refitted, not rebuilt.
  void updatePositions(const TriangleSoup& moved);
  void sceneMoved(const FrameContext& context, const SceneChanges& changes) override;

 private:
  gl::Program mSplat, mSplatFragment;
  gl::Texture mGrid;  // micro.traversal fragment: sizes the rasterised roots × VPLs grid (nothing is written to it)
  gl::Framebuffer mGridTarget;
  IsmAtlas mAtlas;
  MicroHierarchyGpu mHierarchy;
  int mVpls = 0;
};

}  // namespace ml
