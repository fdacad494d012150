#include "passes/light_shadow/LightShadowPass.h"

#include <algorithm>

#include "gl/State.h"
#include "passes/common/GpuScene.h"
#include "passes/common/SpotLightFrames.h"

namespace ml {

namespace {
// Distance written where no geometry is seen: farther than anything, so nothing is shadowed there (m).
constexpr float kNoOccluderDistance = 1e30f;
}  // namespace

void LightShadowPass::registerSettings(PropertyRegistry& r) {
  r.addInt("light_shadow.resolution", 1024, 16, 8192, "texels", "width and height of each spot light's shadow map");
}

LightShadowPass::LightShadowPass()
    : mProgram({{gl::Stage::Vertex, "passes/light_shadow/light_shadow.vert"},
                {gl::Stage::Fragment, "passes/light_shadow/light_shadow.frag"}},
               "", "light_shadow") {}

void LightShadowPass::setup(const FrameContext& c) {
  const int resolution = c.settings.getInt("light_shadow.resolution");
  const int layers = int(std::min<size_t>(c.scene.lights.size(), ML_MAX_SPOT_LIGHTS));
  if (resolution != mResolution || layers != mLayers) {
    mResolution = resolution;
    mLayers = layers;
    mDistance = gl::Texture(gl::Format::R32F, resolution, resolution, std::max(layers, 1), gl::Filter::Nearest,
                            "light_shadow.distance");
    mDepth = gl::Texture(gl::Format::Depth32F, resolution, resolution, std::max(layers, 1), gl::Filter::Nearest,
                         "light_shadow.zbuffer");
    mFramebuffers.clear();
    for (int i = 0; i < layers; ++i) {
      gl::Framebuffer fb("light_shadow layer " + std::to_string(i));
      fb.attach(mDistance, 0, i);
      fb.attachDepth(mDepth, i);
      fb.finish(1, "light_shadow");
      mFramebuffers.push_back(std::move(fb));
    }
  }
  c.resources.put("light_shadow.distance", &mDistance);
}

void LightShadowPass::execute(const FrameContext& c) {
  const Aabb& bounds = c.gpuScene.bounds();
  mProgram.use();
  gl::setViewport(0, 0, mResolution, mResolution);
  gl::setDepth(gl::DepthTest::Less, true);
  gl::setCull(gl::Cull::None);
  for (int i = 0; i < mLayers; ++i) {
    const SpotLight& light = c.scene.lights[size_t(i)];
    const SpotShadowFrame frame = spotShadowFrame(light, bounds);
    mFramebuffers[size_t(i)].bind();
    gl::clearColor(mFramebuffers[size_t(i)], 0, glm::vec4(kNoOccluderDistance));
    gl::clearDepth(mFramebuffers[size_t(i)], 1.0f);
    mProgram.set("uLightViewProjection", frame.viewProjection);
    mProgram.set("uLightPosition", light.position);
    for (const auto& draw : c.gpuScene.draws())
      gl::drawTriangles(c.gpuScene.vertexArray(), draw.indexCount, size_t(draw.firstIndex));
  }
}

}  // namespace ml
