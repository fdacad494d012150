#include "passes/gbuffer/GBufferPass.h"

#include "gl/State.h"
#include "passes/common/GpuScene.h"
#include "shared/Bindings.h"

namespace ml {

void GBufferPass::registerSettings(PropertyRegistry&) {}

GBufferPass::GBufferPass()
    : mProgram({{gl::Stage::Vertex, "common/scene.vert"},
                {gl::Stage::Fragment, "passes/gbuffer/gbuffer.frag"}},
               "", "gbuffer") {}

void GBufferPass::setup(const FrameContext& c) {
  const glm::ivec2 size{c.camera.width, c.camera.height};
  if (size != mSize) {
    mSize = size;
    // Full float for position/normal: later passes (VPL gather, SSBC) difference nearby points.
    mPosition = gl::Texture(gl::Format::RGBA32F, size.x, size.y, 0, gl::Filter::Nearest, "gbuffer.position");
    mNormal = gl::Texture(gl::Format::RGBA32F, size.x, size.y, 0, gl::Filter::Nearest, "gbuffer.normal");
    mAlbedo = gl::Texture(gl::Format::RGBA16F, size.x, size.y, 0, gl::Filter::Nearest, "gbuffer.albedo");
    mEmission = gl::Texture(gl::Format::RGBA16F, size.x, size.y, 0, gl::Filter::Nearest, "gbuffer.emission");
    mViewDepth = gl::Texture(gl::Format::R32F, size.x, size.y, 0, gl::Filter::Nearest, "gbuffer.depth");
    mDepth = gl::Texture(gl::Format::Depth32F, size.x, size.y, 0, gl::Filter::Nearest, "gbuffer.zbuffer");
    mFramebuffer = gl::Framebuffer("gbuffer");
    mFramebuffer.attach(mPosition, 0);
    mFramebuffer.attach(mNormal, 1);
    mFramebuffer.attach(mAlbedo, 2);
    mFramebuffer.attach(mEmission, 3);
    mFramebuffer.attach(mViewDepth, 4);
    mFramebuffer.attachDepth(mDepth);
    mFramebuffer.finish(5, "gbuffer");
  }
  c.resources.put("gbuffer.position", &mPosition);
  c.resources.put("gbuffer.normal", &mNormal);
  c.resources.put("gbuffer.albedo", &mAlbedo);
  c.resources.put("gbuffer.emission", &mEmission);
  c.resources.put("gbuffer.depth", &mViewDepth);
}

void GBufferPass::execute(const FrameContext& c) {
  mFramebuffer.bind();
  gl::setViewport(0, 0, mSize.x, mSize.y);
  for (int i = 0; i < 5; ++i) gl::clearColor(mFramebuffer, i, glm::vec4(0.0f));
  gl::clearDepth(mFramebuffer, 1.0f);
  gl::setDepth(gl::DepthTest::Less, true);
  gl::setCull(gl::Cull::None);  // walls are single quads seen from either side
  mProgram.use();
  mProgram.set("uViewProjection", c.camera.viewProjection);
  mProgram.set("uCameraPosition", c.camera.position);
  mProgram.set("uCameraForward", c.camera.forward);
  c.gpuScene.drawWithMaterials(mProgram);
}

}  // namespace ml
