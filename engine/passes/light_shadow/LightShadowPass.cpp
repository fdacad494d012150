#include "passes/light_shadow/LightShadowPass.h"

#include <algorithm>

#include "gl/State.h"
#include "passes/common/Predicates.h"
#include "passes/common/GpuScene.h"
#include "passes/common/SpotLightFrames.h"
#include "shared/Views.h"

namespace ml {

namespace {
// Distance written where no geometry is seen: farther than anything, so nothing is shadowed there (m).
constexpr float kNoOccluderDistance = 1e30f;
}  // namespace

PassDescriptor LightShadowPass::describe() {
  PassDescriptor d;
  d.name = "light_shadow";
  d.summary = "one perspective distance map per spot light";
  d.create = [] { return std::make_unique<LightShadowPass>(); };
  d.registerSettings = [](PropertyRegistry& r, const PassRegistry&) {
    r.addInt("light_shadow.resolution", 1024, 16, 8192, "texels", "width and height of each spot light's shadow map");
  };
  d.enabled = spotLightsPresent;
  d.outputs = {{"light_shadow.distance", ResourceKind::Texture2DArray, gl::Format::R32F,
                SizeRule::fromSetting("light_shadow.resolution", true),
                "distance from the light (m) per texel, a layer per spot light", std::nullopt,
                {{"light_depth", ML_VIEW_LIGHT_DISTANCE, '7', "the first spot light's distance map / far as grey"}}}};
  return d;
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
    mDepth = gl::Texture(gl::Format::Depth32F, resolution, resolution, std::max(layers, 1), gl::Filter::Nearest,
                         "light_shadow.zbuffer");
    mFramebuffers = std::vector<TargetFramebuffer>(size_t(layers));
  }
}

void LightShadowPass::execute(const FrameContext& c) {
  const Aabb& bounds = c.gpuScene.bounds();
  mProgram.use();
  gl::setViewport(0, 0, mResolution, mResolution);
  gl::setDepth(gl::DepthTest::Less, true);
  gl::setCull(gl::Cull::None);
  const gl::Texture& distance = c.resources.get("light_shadow.distance");
  for (int i = 0; i < mLayers; ++i) {
    const SpotLight& light = c.scene.lights[size_t(i)];
    const SpotShadowFrame frame = spotShadowFrame(light, bounds);
    const gl::Framebuffer& fb = mFramebuffers[size_t(i)].get({&distance}, &mDepth, "light_shadow layer", i);
    fb.bind();
    gl::clearColor(fb, 0, glm::vec4(kNoOccluderDistance));
    gl::clearDepth(fb, 1.0f);
    mProgram.set("uLightViewProjection", frame.viewProjection);
    mProgram.set("uLightPosition", light.position);
    c.gpuScene.drawGeometry();
  }
}

}  // namespace ml
