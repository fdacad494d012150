#pragma once
// vpl_transmittance (media.vpl_transmittance = atlas): per VPL slot a paraboloid tile of the medium's optical depth
// along each direction from the VPL (six nodes inside the grid's box, glsl/passes/vpl_transmittance/build.frag),
// so the VPL gathers look up τ(VPL, receiver) instead of marching every connection through the grid.
#include "gl/Program.h"
#include "passes/Pass.h"
#include "passes/common/TargetFramebuffer.h"

namespace ml {

class VplTransmittancePass final : public Pass {
 public:
  static PassDescriptor describe();
  VplTransmittancePass();
  void setup(const FrameContext& context) override;
  void execute(const FrameContext& context) override;
  bool reloadShaders() override { return mBuild.reload(); }

 private:
  gl::Program mBuild;
  gl::Texture mA, mB;
  gl::Framebuffer mFramebuffer;
  int mColumns = 1, mTile = 0, mSlots = 0;
};

}  // namespace ml
