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
  if (resolution != mResolution || layers != mLayers) {
    mResolution = resolution;
    mLayers = layers;
    auto make = [&](gl::Format f, const char* label) {
      return gl::Texture(f, resolution, resolution, layers, gl::Filter::Nearest, label);
    };
    mPosition = make(gl::Format::RGBA32F, "rsm.position");
    mNormal = make(gl::Format::RGBA32F, "rsm.normal");
    mFlux = make(gl::Format::RGBA32F, "rsm.flux");
    mDepth = make(gl::Format::Depth32F, "rsm.zbuffer");
    mFramebuffers.clear();
    for (int i = 0; i < layers; ++i) {
      gl::Framebuffer fb("rsm layer " + std::to_string(i));
      fb.attach(mPosition, 0, i);
      fb.attach(mNormal, 1, i);
      fb.attach(mFlux, 2, i);
      fb.attachDepth(mDepth, i);
      fb.finish(3, "rsm");
      mFramebuffers.push_back(std::move(fb));
    }
  }
  if (!mLights.id()) mLights = gl::Buffer(sizeof(gpu::SpotLightBlockGpu), nullptr, "rsm lights");
  c.resources.put("rsm.position", &mPosition);
  c.resources.put("rsm.normal", &mNormal);
  c.resources.put("rsm.flux", &mFlux);
}

void RsmPass::execute(const FrameContext& c) {
  const gpu::SpotLightBlockGpu block = spotLightBlock(c.scene.lights, c.gpuScene.bounds());
  mLights.update(0, sizeof(block), &block);
  mLights.bindUniform(ML_BINDING_SPOT_LIGHTS);
  mProgram.use();
  gl::setViewport(0, 0, mResolution, mResolution);
  gl::setDepth(gl::DepthTest::Less, true);
  gl::setCull(gl::Cull::None);
  for (int i = 0; i < mLayers; ++i) {
    const gl::Framebuffer& fb = mFramebuffers[size_t(i)];
    fb.bind();
    for (int a = 0; a < 3; ++a) gl::clearColor(fb, a, glm::vec4(0.0f));
    gl::clearDepth(fb, 1.0f);
    if (size_t(i) >= c.scene.lights.size()) continue;  // no lights: one empty layer
    mProgram.set("uViewProjection", block.lights[i].viewProjection);
    mProgram.set("uLight", i);
    mProgram.set("uResolution", mResolution);
    c.gpuScene.drawWithMaterials(mProgram);
  }
}

}  // namespace ml
