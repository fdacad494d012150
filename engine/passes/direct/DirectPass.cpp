#include "passes/direct/DirectPass.h"

#include "gl/State.h"
#include "passes/common/GpuScene.h"
#include "passes/common/SpotLightFrames.h"
#include "shared/Bindings.h"

namespace ml {

void DirectPass::registerSettings(PropertyRegistry& r) {
  r.addBool("direct.shadows", true, "test visibility against the spot lights' shadow maps");
  r.addFloat("direct.shadow_bias", 0.002, 0.0, 1.0, "m",
             "distance subtracted from the receiver's distance to the light before the shadow comparison");
  r.addFloat("direct.shadow_normal_offset", 1.5, 0.0, 16.0, "texels",
             "receiver moved along its normal by this many shadow-map texel footprints, times pcf_radius + 1 "
             "(slope-scaled bias that covers the PCF kernel)");
  r.addInt("direct.pcf_radius", 1, 0, 8, "texels", "percentage-closer filtering radius; (2r+1)^2 taps");
}

DirectPass::DirectPass()
    : mProgram({{gl::Stage::Vertex, "common/fullscreen.vert"}, {gl::Stage::Fragment, "passes/direct/direct.frag"}},
               "", "direct") {}

void DirectPass::setup(const FrameContext& c) {
  mTarget.resize({c.camera.width, c.camera.height}, gl::Format::RGBA32F, "direct.radiance");
  if (!mLights.id()) mLights = gl::Buffer(sizeof(gpu::SpotLightBlockGpu), nullptr, "direct lights");
  c.resources.put("direct.radiance", &mTarget.texture());
}

void DirectPass::execute(const FrameContext& c) {
  const gpu::SpotLightBlockGpu block = spotLightBlock(c.scene.lights, c.gpuScene.bounds());
  mLights.update(0, sizeof(block), &block);
  mLights.bindUniform(ML_BINDING_SPOT_LIGHTS);
  c.resources.get("gbuffer.position").bind(ML_UNIT_GBUFFER_POSITION);
  c.resources.get("gbuffer.normal").bind(ML_UNIT_GBUFFER_NORMAL);
  c.resources.get("gbuffer.albedo").bind(ML_UNIT_GBUFFER_ALBEDO);
  c.resources.get("light_shadow.distance").bind(ML_UNIT_SHADOW_DISTANCE);
  mTarget.framebuffer().bind();
  gl::setViewport(0, 0, mTarget.size().x, mTarget.size().y);
  mProgram.use();
  mProgram.set("uShadows", c.settings.getBool("direct.shadows") ? 1 : 0);
  mProgram.set("uShadowBias", c.settings.getFloat("direct.shadow_bias"));
  mProgram.set("uNormalOffsetTexels", c.settings.getFloat("direct.shadow_normal_offset"));
  mProgram.set("uPcfRadius", c.settings.getInt("direct.pcf_radius"));
  gl::drawFullscreenTriangle();
}

}  // namespace ml
