#include "passes/rsm/RsmPass.h"

#include <algorithm>

#include "gl/State.h"
#include "passes/common/GpuScene.h"
#include "passes/common/SpotLightFrames.h"
#include "shared/Bindings.h"

namespace ml {

void RsmPass::registerSettings(PropertyRegistry& r) {
  r.addInt("rsm.resolution", 256, 8, 4096, "texels",
           "width and height of each spot light's reflective shadow map (VPLs are drawn from its texels)");
}

RsmPass::RsmPass()
    : mProgram({{gl::Stage::Vertex, "common/scene.vert"}, {gl::Stage::Fragment, "passes/rsm/rsm.frag"}}, "",
               "rsm") {}

void RsmPass::setup(const FrameContext& c) {
  const int resolution = c.settings.getInt("rsm.resolution");
  const int layers = std::max(1, int(std::min<size_t>(c.scene.lights.size(), ML_MAX_SPOT_LIGHTS)));
  mTargets.resize(resolution, layers, "rsm");
  if (!mLights.id()) mLights = gl::Buffer(sizeof(gpu::SpotLightBlockGpu), nullptr, "rsm lights");
  c.resources.put("rsm.position", &mTargets.position());
  c.resources.put("rsm.normal", &mTargets.normal());
  c.resources.put("rsm.flux", &mTargets.flux());
}

void RsmPass::execute(const FrameContext& c) {
  const gpu::SpotLightBlockGpu block = spotLightBlock(c.scene.lights, c.gpuScene.bounds());
  mLights.update(0, sizeof(block), &block);
  mLights.bindUniform(ML_BINDING_SPOT_LIGHTS);
  mProgram.use();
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
