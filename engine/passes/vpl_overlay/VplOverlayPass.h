#pragma once
// vpl_overlay: the viewer's picture of the VPLs. With vpl_overlay.show it draws every used slot of
// vpl_sample.vpls as a point, coloured by bounce, over the display image (in place, after tonemap); points
// behind the visible surface at their pixel (gbuffer.depth) are dimmed. Reads tonemap.display, gbuffer.depth
// and vpl_sample.vpls; writes tonemap.display (PNG output and the viewer show it; EXR layers do not).
#include "gl/Program.h"
#include "passes/Pass.h"

namespace ml {

class VplOverlayPass final : public Pass {
 public:
  static void registerSettings(PropertyRegistry& registry);
  VplOverlayPass();
  std::string name() const override { return "vpl_overlay"; }
  std::vector<std::string> reads() const override {
    return {"tonemap.display", "gbuffer.depth", "vpl_sample.vpls"};
  }
  std::vector<std::string> writes() const override { return {"tonemap.display"}; }
  void setup(const FrameContext& context) override;
  void execute(const FrameContext& context) override;
  bool reloadShaders() override { return mProgram.reload(); }

 private:
  gl::Program mProgram;
  // Draws into the tonemap pass's display texture; rebuilt when that texture is reallocated (a new size).
  gl::Framebuffer mFramebuffer;
  const gl::Texture* mTarget = nullptr;
  gl::Handle mTargetId = 0;
  glm::ivec2 mTargetSize{0};
};

}  // namespace ml
