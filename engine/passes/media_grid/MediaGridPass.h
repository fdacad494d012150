#pragma once
// media_grid: the scene's medium on the GPU (descriptor in MediaGridPass.cpp): its density grid as a dense 3D
// texture (half float; box-filtered down to media.max_resolution texels a side when larger), a coarse majorant grid
// (the max density per ML_MEDIA_BRICK³ brick and its apron) for empty-space skipping, and the MediumBlock
// (transform, σ_t scale, albedo, g).
#include "passes/Pass.h"
#include "shared/Media.h"

namespace ml {

class MediaGridPass final : public Pass {
 public:
  static PassDescriptor describe();
  void setup(const FrameContext& context) override;
  void execute(const FrameContext& context) override;
  bool reloadShaders() override { return true; }
  void sceneMoved(const FrameContext& context, const SceneChanges& changes) override;

 private:
  void placeBlock(const Medium& medium);  // the block's world -> grid transform and step from the medium's
  gl::Texture mDensity, mMajorant, mMajorantView;
  gpu::MediumGpu mBlock{};
  const Medium* mMedium = nullptr;
  int mMaxResolution = 0;
  int mFactor = 1;
  glm::ivec3 mSize{1};
};

}  // namespace ml
