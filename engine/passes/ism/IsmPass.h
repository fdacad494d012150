#pragma once
// ism: imperfect shadow maps [RGKSDK09] (engine/README.md, The frame as a graph): every VPL's paraboloid depth map rendered from a few
// thousand surface points (its own slice of one area-proportional point set) into one atlas, then the holes
// filled by pull-push over the whole atlas at once. Reads vpl_sample.vpls; writes ism.atlas_raw (the splat) and
// ism.atlas (after pull-push; the same texture when ism.pull_push is off), texels = distance / scene diameter.
#include <memory>

#include "gl/Program.h"
#include "passes/Pass.h"
#include "passes/ism/IsmAtlas.h"
#include "passes/ism/IsmMath.h"
#include "passes/ism/IsmPointSet.h"

namespace ml {

class IsmPass final : public Pass {
 public:
  static PassDescriptor describe();
  static void registerSettings(PropertyRegistry& registry);
  IsmPass();
  void setup(const FrameContext& context) override;
  void execute(const FrameContext& context) override;
  bool reloadShaders() override;

  const ism::AtlasLayout& layout() const { return mAtlas.layout(); }
  const IsmPointSet& pointSet() const { return mPointSet; }
  const TriangleSoup& triangles() const { return mSoup; }
  const gl::Buffer& points() const { return mPoints; }  // world positions (vec4, w = 1), as the splat reads them
  // Recomputes the points' world positions from new vertex positions (same triangles) and uploads them: what an
  // animated scene calls each frame it moves.
  void updatePositions(const TriangleSoup& moved);
  void sceneMoved(const FrameContext& context, const SceneChanges& changes) override;

 private:
  void splatRaster(const FrameContext& c, int vpls);
  void splatCompute(const FrameContext& c, int vpls);

  gl::Program mSplatRaster, mSplatCompute;
  IsmAtlas mAtlas;
  int mVpls = 0, mPointsPerMap = 0;
  bool mCompute = false;
  uint32_t mSeed = 0;
  const Scene* mScene = nullptr;
  TriangleSoup mSoup;
  IsmPointSet mPointSet;
  gl::Buffer mPoints;
};

}  // namespace ml
