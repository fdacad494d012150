#pragma once
// rsm: each spot light renders a reflective shadow map [DS05] (DESIGN.md §3) into one layer of three array
// textures: world position (w = 1 where a surface is seen), normal (on the side facing the light) and the flux
// the texel reflects, Φ_p = ρ I(ω) ω_p with ω_p the texel's exact solid angle. The frustum is the light's
// shadow frustum (SpotLightFrames.h), which contains the whole cone. Writes rsm.position, rsm.normal, rsm.flux.
#include "gl/Program.h"
#include "passes/Pass.h"
#include "passes/common/RsmTargets.h"

namespace ml {

class RsmPass final : public Pass {
 public:
  static void registerSettings(PropertyRegistry& registry);
  RsmPass();
  std::string name() const override { return "rsm"; }
  std::vector<std::string> reads() const override { return {}; }
  std::vector<std::string> writes() const override { return {"rsm.position", "rsm.normal", "rsm.flux"}; }
  void setup(const FrameContext& context) override;
  void execute(const FrameContext& context) override;
  bool reloadShaders() override { return mProgram.reload(); }

 private:
  gl::Program mProgram;
  RsmTargets mTargets;
  gl::Buffer mLights;
};

}  // namespace ml
