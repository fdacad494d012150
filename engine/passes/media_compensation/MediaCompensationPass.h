#pragma once
// media_compensation: approximate bias compensation in the medium [ENSD12] (engine/README.md, Formulas;
// glsl/passes/media_compensation/compensate.frag): per camera-ray sample, media_compensation.iterations new path
// vertices inside the bounding region, connected to the spot lights and the VPLs with transmittance and no
// visibility test. At media_vpl's low resolution and interleaving, upsampled the same way. Writes
// media_compensation.radiance (EXR layer media_compensation), the second step alone (media_compensation_2) and
// the heat map.
#include "gl/Program.h"
#include "passes/Pass.h"
#include "passes/common/MediaGather.h"

namespace ml {

class MediaCompensationPass final : public Pass {
 public:
  static PassDescriptor describe();
  MediaCompensationPass();
  void setup(const FrameContext& context) override;
  void execute(const FrameContext& context) override;
  bool reloadShaders() override;

 private:
  gl::Program mCompensate, mUpsample, mHeat;
  LowResolutionTargets mLow;
  TargetFramebuffer mHeatTarget;
};

}  // namespace ml
