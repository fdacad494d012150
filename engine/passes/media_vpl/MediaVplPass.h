#pragma once
// media_vpl: multiple scattering in the medium from the VPLs (surface VPLs and the media VPLs of the random walks,
// engine/README.md, Formulas): along each camera ray, at 1/media_vpl.scale of the screen with interleaved VPL
// subsets, Σ_i σ_s p(θ_x) Φ_i I_i τ V min(1/d², b) and the clamped-away max(1/d² − b, 0) part, upsampled
// depth-aware to the screen. Writes media_vpl.radiance (EXR layer media_multiple) and media_vpl.residual
// (media_residual).
#include "gl/Program.h"
#include "passes/Pass.h"
#include "passes/common/MediaGather.h"

namespace ml {

class MediaVplPass final : public Pass {
 public:
  static PassDescriptor describe();
  MediaVplPass();
  void setup(const FrameContext& context) override;
  void execute(const FrameContext& context) override;
  bool reloadShaders() override { return mGather.reload() && mUpsample.reload(); }

 private:
  gl::Program mGather, mUpsample;
  LowResolutionTargets mLow;
};

}  // namespace ml
