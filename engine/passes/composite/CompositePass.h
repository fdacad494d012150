#pragma once
// composite: sums the radiance layers of the frame into composite.combined (the EXR layer "combined"):
// emission seen directly + direct light (+ indirect terms as later passes add them). Inputs that the frame
// does not have (a scene without lights has no direct.radiance) are simply not summed.
#include "gl/Program.h"
#include "passes/Pass.h"
#include "passes/common/ScreenTarget.h"

namespace ml {

class CompositePass final : public Pass {
 public:
  static void registerSettings(PropertyRegistry& registry);
  // The radiance layers summed, in order, when present.
  static const std::vector<std::string>& radianceInputs();
  CompositePass();
  std::string name() const override { return "composite"; }
  std::vector<std::string> reads() const override;
  std::vector<std::string> writes() const override { return {"composite.combined"}; }
  void setup(const FrameContext& context) override;
  void execute(const FrameContext& context) override;
  bool reloadShaders() override { return mProgram.reload(); }

 private:
  gl::Program mProgram;
  ScreenTarget mTarget;
};

}  // namespace ml
