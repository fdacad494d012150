#pragma once
// light_shadow: one perspective depth map per spot light (a layer of an array texture) holding the linear
// distance from the light in metres. Writes light_shadow.distance.
#include "gl/Program.h"
#include "passes/Pass.h"

namespace ml {

class LightShadowPass final : public Pass {
 public:
  static void registerSettings(PropertyRegistry& registry);
  LightShadowPass();
  std::string name() const override { return "light_shadow"; }
  std::vector<std::string> reads() const override { return {}; }
  std::vector<std::string> writes() const override { return {"light_shadow.distance"}; }
  void setup(const FrameContext& context) override;
  void execute(const FrameContext& context) override;
  bool reloadShaders() override { return mProgram.reload(); }

 private:
  gl::Program mProgram;
  gl::Texture mDistance, mDepth;
  std::vector<gl::Framebuffer> mFramebuffers;
  int mResolution = 0;
  int mLayers = 0;
};

}  // namespace ml
