#pragma once
// ssbc: screen-space bias compensation [NED11] (engine/README.md, Formulas): restores the short-range transport that clamping
// G to b removed, L = L_e + Σ_{k≥0} T_r^k (T L_e + T_b L^): ssbc.iterations times, the residual operator T_r is
// integrated over the G-buffer within the bounding radius 1/√b (brute force, or hierarchically over a pyramid of
// the G-buffer and the illumination refined where a discontinuity test fails) and the results are added.
// Reads the G-buffer, direct.radiance and vpl_gather.indirect; writes ssbc.compensation (EXR layer
// "compensation"), ssbc.iteration_1/2 ("compensation_1", "compensation_2") and ssbc.samples ("ssbc_samples").
#include <array>
#include <cstdint>

#include "gl/Program.h"
#include "passes/Pass.h"
#include "passes/common/TargetFramebuffer.h"
#include "shared/Bindings.h"

namespace ml {

class SsbcPass final : public Pass {
 public:
  static PassDescriptor describe();
  static void registerSettings(PropertyRegistry& registry);
  // Whether the frame needs the pass: iterations > 0 and a finite bound (with b = ∞ nothing is clamped).
  static bool needed(const Settings& settings);
  SsbcPass();
  void setup(const FrameContext& context) override;
  void execute(const FrameContext& context) override;
  bool reloadShaders() override;

  static constexpr int kMaxIterations = ML_SSBC_MAX_ITERATIONS;

  // The last frame's patch recording (ssbc.replay; reads GPU buffers back, for tests and diagnostics): receivers
  // whose patches were recorded and replayed, their patches, and the pool's reserved and total entries. All zero
  // when the frame did not record.
  struct PatchStats {
    uint64_t recordedReceivers = 0, recordedPatches = 0, reservedEntries = 0, poolEntries = 0;
  };
  PatchStats patchStats() const;

 private:
  static constexpr int kPublishedIterations = 2;  // ssbc.iteration_1 and _2 (layers compensation_1, _2)
  struct Target {
    gl::Texture ownColour, ownStats;  // when not published
    TargetFramebuffer framebuffer;
  };
  const gl::Texture& colour(const FrameContext& c, int iteration) const;
  const gl::Framebuffer& iterationFramebuffer(const FrameContext& c, int iteration);
  // The uniforms of integrate.glsl, and uScale when scale > 0.
  void setIntegrateUniforms(const FrameContext& c, gl::Program& program, float pixelSize, int scale);
  // Sizes the patch index and pool for this size and scale (when later iterations can replay them).
  void setupPatches(bool wanted);
  void releasePatches();
  // ssbc.replay on, more than one iteration, the hierarchical integrator.
  static bool replayWanted(const Settings& settings);
  // ssbc.scale > 1: the low-resolution receiver grid; (0, 0) at scale 1.
  glm::ivec2 lowSize() const;
  bool patchesReady() const { return mPatchPoolEntries > 0; }
  bool mPatchesUsed = false;
  size_t mPatchPoolBytes = 0;
  gl::Program mGeometry0, mGeometryReduce, mRadiance0, mRadianceReduce, mIntegrate, mUpsample, mIntegrateList,
      mScatter, mSum;
  // ssbc.scale > 1: one iteration's integral on the low-resolution grid (colour, statistics); the interpolated
  // pixels (colour, statistics, place in the compact target of those that integrate at themselves); the compact
  // target and the list of those pixels (per iteration a count, then packed coordinates).
  gl::Texture mLowColour, mLowStats, mUpColour, mUpStats, mPlace, mCompactColour, mCompactStats;
  gl::Framebuffer mLowTarget, mUpTarget, mCompactTarget;
  gl::Buffer mList;
  // The first iteration's patches per receiver slot, replayed by the later ones (shared/Ssbc.h): the index (one
  // uvec2 per slot: the low-resolution grid's texels, then the pixels) and the pool (a counter, then entries).
  gl::Buffer mPatchIndex, mPatchPool;
  uint32_t mPatchPoolEntries = 0;
  int mScale = 1;
  gl::Texture mArea, mNormal, mShape, mRadiance;  // pyramids
  std::vector<gl::Framebuffer> mGeometryLevels, mRadianceLevels;
  std::array<Target, kMaxIterations> mIterations;
  TargetFramebuffer mSumFramebuffer;
  glm::ivec2 mSize{0}, mPyramidSize{0};
  int mLevels = 0;
};

}  // namespace ml
