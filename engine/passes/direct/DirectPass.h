#pragma once
// direct: spot light radiance on the G-buffer with shadow-map visibility. Reads gbuffer.position/normal/albedo
// and light_shadow.distance; writes direct.radiance (the EXR layer "direct").
#include "gl/Program.h"
#include "passes/Pass.h"
#include "passes/common/ScreenTarget.h"

namespace ml {

class DirectPass final : public Pass {
 public:
  static void registerSettings(PropertyRegistry& registry);
  DirectPass();
  std::string name() const override { return "direct"; }
  std::vector<std::string> reads() const override {
    return {"gbuffer.position", "gbuffer.normal", "gbuffer.albedo", "light_shadow.distance"};
  }
  std::vector<std::string> writes() const override { return {"direct.radiance"}; }
  void setup(const FrameContext& context) override;
  void execute(const FrameContext& context) override;
  bool reloadShaders() override { return mProgram.reload(); }

 private:
  gl::Program mProgram;
  ScreenTarget mTarget;
  gl::Buffer mLights;
};

}  // namespace ml
