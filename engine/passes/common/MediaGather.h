#pragma once
// What the media gathers (media_vpl, media_compensation) share: their bindings and uniforms, and the
// low-resolution targets: two RGBA32F textures at 1/scale of the screen (rounded up) and their framebuffer, and
// the depth-aware upsample to the screen outputs (glsl/passes/media_vpl/upsample.frag).
#include <cmath>
#include <string>

#include <glm/glm.hpp>

#include "gl/Program.h"
#include "gl/Resources.h"
#include "gl/State.h"
#include "passes/Pass.h"
#include "passes/common/MediaBindings.h"
#include "passes/common/TargetFramebuffer.h"
#include "passes/common/VplSlots.h"
#include "passes/common/VplVisibility.h"
#include "shared/Bindings.h"
#include "shared/Vpl.h"

namespace ml {

// What both media gathers bind and set (glsl/passes/media_vpl/inscatter.glsl, march.glsl): the VPL list, the
// G-buffer's positions, visibility and transmittance, and the uniforms of the low-resolution march; `stepKey` names
// the pass's camera-ray step setting. Leaves `program` in use.
inline void bindMediaGather(const FrameContext& c, gl::Program& program, const std::string& stepKey) {
  const float bound = c.settings.getFloat("vpl_gather.bound");
  c.resources.getBuffer("vpl_sample.vpls").bindStorage(ML_BINDING_VPLS);
  c.resources.get("gbuffer.position").bind(ML_UNIT_GBUFFER_POSITION);
  program.use();
  bindVplVisibility(c, program);
  bindVplTransmittance(c, program);
  program.set("uCount", vplSlots(c.scene, c.settings));
  program.set("uBound", std::isinf(bound) ? -1.0f : bound);
  program.set("uScale", c.settings.getInt("media_vpl.scale"));
  program.set("uInterleave", c.settings.getInt("media_vpl.interleave"));
  program.set("uStep", c.settings.getFloat(stepKey));
  program.set("uJitter", c.settings.getBool("media.jitter") ? 1 : 0);
}

class LowResolutionTargets {
 public:
  static glm::ivec2 sizeFor(glm::ivec2 screen, int scale) { return (screen + glm::ivec2(scale - 1)) / scale; }

  void resize(glm::ivec2 screen, int scale, const std::string& label) {
    const glm::ivec2 s = sizeFor(screen, scale);
    if (s == mSize) return;
    mSize = s;
    mA = gl::Texture(gl::Format::RGBA32F, s.x, s.y, 0, gl::Filter::Nearest, label + ".low_a");
    mB = gl::Texture(gl::Format::RGBA32F, s.x, s.y, 0, gl::Filter::Nearest, label + ".low_b");
    mFramebuffer = gl::Framebuffer(label + " low");
    mFramebuffer.attach(mA, 0);
    mFramebuffer.attach(mB, 1);
    mFramebuffer.finish(2, label + " low");
  }
  // Binds the low-resolution framebuffer and viewport for the gather's draw.
  void bindForGather() const {
    mFramebuffer.bind();
    gl::setViewport(0, 0, mSize.x, mSize.y);
  }
  // Draws the upsample into the two screen outputs.
  void upsample(const FrameContext& c, gl::Program& program, gl::Texture& outA, gl::Texture& outB, int scale,
                int interleave, float depthTolerance, const std::string& label) {
    c.resources.get("gbuffer.position").bind(ML_UNIT_GBUFFER_POSITION);
    mA.bind(ML_UNIT_SOURCE);
    mB.bind(ML_UNIT_SOURCE_2);
    program.use();
    program.set("uScale", scale);
    program.set("uInterleave", interleave);
    program.set("uDepthTolerance", depthTolerance);
    mOut.get({&outA, &outB}, nullptr, label).bind();
    gl::setViewport(0, 0, outA.width(), outA.height());
    gl::drawFullscreenTriangle();
  }
  glm::ivec2 size() const { return mSize; }
  const gl::Texture& a() const { return mA; }
  const gl::Texture& b() const { return mB; }

 private:
  gl::Texture mA, mB;
  gl::Framebuffer mFramebuffer;
  TargetFramebuffer mOut;
  glm::ivec2 mSize{0};
};

}  // namespace ml
