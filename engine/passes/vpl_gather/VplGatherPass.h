#pragma once
// vpl_gather: deferred VPL lighting with the bounded geometry term (engine/README.md, Formulas) and interleaved sampling with a
// geometry-aware blur [Seg06]. Reads the G-buffer, vpl_sample.vpls and (visibility = exact) shadow_exact.atlas;
// writes vpl_gather.indirect (T_b L^, EXR layer "indirect"), vpl_gather.residual (the max(G − b, 0) part that
// clamping removes, EXR layer "residual") and vpl_gather.emitter_direct (the emitter VPLs' bounded share: direct light
// from emissive surfaces, EXR layer "emitter_direct") and vpl_gather.level (the shading level and the culled
// fraction per pixel, EXR layer "gather_level"). Hierarchical shading and exact per-tile culling:
// GatherHierarchy.h.
#include "gl/Program.h"
#include "passes/Pass.h"
#include "passes/common/ScreenTarget.h"
#include "passes/common/TargetFramebuffer.h"
#include "passes/vpl_gather/GatherHierarchy.h"

namespace ml {

class VplGatherPass final : public Pass {
 public:
  static PassDescriptor describe();
  static void registerSettings(PropertyRegistry& registry);
  VplGatherPass();
  void setup(const FrameContext& context) override;
  void execute(const FrameContext& context) override;
  bool reloadShaders() override;

 private:
  struct RawTargets {
    gl::Texture first, second, third;
    gl::Framebuffer framebuffer;
    glm::ivec2 size{0};
    void resize(glm::ivec2 s, const std::string& label);
  };
  gl::Program mGather, mResolve;
  RawTargets mRaw;          // without hierarchical shading
  GatherHierarchy mHierarchy;  // vpl_gather.hierarchical
  GatherCulling mCulling;      // vpl_gather.cull
  TargetFramebuffer mOut;  // the renderer's vpl_gather.indirect, .residual, .emitter_direct and .level
  std::string mVisibility;
};

}  // namespace ml
