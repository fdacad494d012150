#pragma once
// emitters: the scene's emissive triangles as emitter VPLs (EmitterSampling.h; engine/README.md, Formulas
// "Emitters"), sampled on the CPU in proportion to their flux and uploaded when the scene, emitters.count or
// vpl_sample.seed change. Writes the buffer emitters.vpls (emitters.count VplGpu, tagged ML_VPL_EMITTER_TAG), which
// vpl_sample places after its surface VPLs and uses as the sources of the emitters' further bounces.
#include <vector>

#include "gl/Resources.h"
#include "passes/Pass.h"
#include "passes/emitters/EmitterSampling.h"

namespace ml {

class EmittersPass final : public Pass {
 public:
  static PassDescriptor describe();
  static void registerSettings(PropertyRegistry& registry);
  // The renderer may have (re)allocated emitters.vpls: upload again at the next execute.
  void setup(const FrameContext&) override { mScene = nullptr; }
  // A moved emissive object: its emitter VPLs are sampled again.
  void sceneMoved(const FrameContext&, const SceneChanges& changes) override {
    if (changes.objects) mScene = nullptr;
  }
  void execute(const FrameContext& context) override;
  bool reloadShaders() override { return true; }

 private:
  const Scene* mScene = nullptr;
  std::vector<EmitterTriangle> mTriangles;
  int mCount = -1;
  int mSeed = -1;
};

}  // namespace ml
