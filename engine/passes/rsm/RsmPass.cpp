#include "passes/rsm/RsmPass.h"

#include <algorithm>

#include "gl/State.h"
#include "passes/common/MediaBindings.h"
#include "passes/common/GpuScene.h"
#include "passes/common/Predicates.h"
#include "passes/common/SpotLightFrames.h"
#include "shared/Bindings.h"
#include "shared/Views.h"

namespace ml {

PassDescriptor RsmPass::describe() {
  PassDescriptor d;
  d.name = "rsm";
  d.summary = "each spot light's reflective shadow map: position, normal and reflected flux Φ_p = ρ I(ω) ω_p per texel";
  d.create = [] { return std::make_unique<RsmPass>(); };
  d.registerSettings = [](PropertyRegistry& r, const PassRegistry&) {
    r.addInt("rsm.resolution", 256, 8, 4096, "texels",
             "width and height of each spot light's reflective shadow map (VPLs are drawn from its texels)");
  };
  d.enabled = spotVplsEnabled;
  d.inputs = mediumInputs();  // VPLs behind smoke are dimmed
  const SizeRule size = SizeRule::fromSetting("rsm.resolution", true);
  d.outputs = {
      {"rsm.position", ResourceKind::Texture2DArray, gl::Format::RGBA32F, size,
       "world position per texel, w = 1 where a surface is seen", std::nullopt, {}},
      {"rsm.normal", ResourceKind::Texture2DArray, gl::Format::RGBA32F, size,
       "surface normal on the side facing the light", std::nullopt, {}},
      {"rsm.flux", ResourceKind::Texture2DArray, gl::Format::RGBA32F, size,
       "reflected flux Φ_p (rgb, W) and the texel's solid angle (a, sr)", std::nullopt,
       {{"rsm", ML_VIEW_ARRAY_RADIANCE, 'M', "the first spot light's reflected flux per steradian"}}},
  };
  return d;
}

RsmPass::RsmPass()
    : mProgram({{gl::Stage::Vertex, "common/scene.vert"}, {gl::Stage::Fragment, "passes/rsm/rsm.frag"}}, "",
               "rsm") {}

void RsmPass::setup(const FrameContext&) {}

void RsmPass::execute(const FrameContext& c) {
  mTargets.useTextures(c.resources.get("rsm.position"), c.resources.get("rsm.normal"), c.resources.get("rsm.flux"),
                       "rsm");
  // The lights come from the renderer's Lights block (ML_BINDING_SPOT_LIGHTS); the CPU copy gives the matrices.
  const gpu::SpotLightBlockGpu block = spotLightBlock(c.scene.lights, c.gpuScene.bounds());
  mProgram.use();
  bindMedium(c, mProgram);
  gl::setViewport(0, 0, mTargets.resolution(), mTargets.resolution());
  gl::setCull(gl::Cull::None);
  for (int i = 0; i < mTargets.layers(); ++i) {
    mTargets.bindAndClear(i);  // leaves the depth test on (Less) with writes
    if (size_t(i) >= c.scene.lights.size()) continue;  // no lights: one empty layer
    mProgram.set("uViewProjection", block.lights[i].viewProjection);
    mProgram.set("uLight", i);
    mProgram.set("uResolution", mTargets.resolution());
    c.gpuScene.drawWithMaterials(mProgram);
  }
}

}  // namespace ml
