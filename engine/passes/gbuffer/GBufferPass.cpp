#include "passes/gbuffer/GBufferPass.h"

#include "gl/State.h"
#include "passes/common/GpuScene.h"
#include "shared/Bindings.h"
#include "shared/Views.h"

namespace ml {

namespace {
constexpr const char* kOutputs[] = {"gbuffer.position", "gbuffer.normal", "gbuffer.albedo", "gbuffer.emission",
                                    "gbuffer.depth"};
}

PassDescriptor GBufferPass::describe() {
  PassDescriptor d;
  d.name = "gbuffer";
  d.summary = "rasterises the scene from the camera: world position, normal, albedo, emission, view depth";
  d.create = [] { return std::make_unique<GBufferPass>(); };
  // Full float for position/normal: later passes (VPL gather, SSBC) difference nearby points.
  d.outputs = {
      {"gbuffer.position", ResourceKind::Texture2D, gl::Format::RGBA32F, SizeRule::screen(),
       "world position (m); w = 1 where a surface is seen (coverage)", std::nullopt, {}},
      {"gbuffer.normal", ResourceKind::Texture2D, gl::Format::RGBA32F, SizeRule::screen(), "world normal",
       LayerInfo{"normal", {"X", "Y", "Z"}, "world-space normal, turned to face the camera (materials are two-sided)"},
       {{"normal", ML_VIEW_NORMAL, '5', "world normal as colour"}}},
      {"gbuffer.albedo", ResourceKind::Texture2D, gl::Format::RGBA16F, SizeRule::screen(), "diffuse albedo",
       LayerInfo{"albedo", {"R", "G", "B", "A"}, "diffuse albedo (linear, base colour texture applied)"},
       {{"albedo", ML_VIEW_RADIANCE, '4', "albedo"}}},
      {"gbuffer.emission", ResourceKind::Texture2D, gl::Format::RGBA32F, SizeRule::screen(), "emitted radiance",
       LayerInfo{"emission", {"R", "G", "B", "A"}, "emitted radiance of the surface seen in each pixel"},
       {{"emission", ML_VIEW_RADIANCE, '3', "emitted radiance"}}},
      {"gbuffer.depth", ResourceKind::Texture2D, gl::Format::R32F, SizeRule::screen(), "view depth (m)",
       LayerInfo{"depth", {"Z"}, "view-space depth along the camera axis, metres (0 where nothing is hit)"},
       {{"depth", ML_VIEW_DEPTH, '6', "view depth / far as grey"}}},
  };
  return d;
}

GBufferPass::GBufferPass()
    : mProgram({{gl::Stage::Vertex, "common/scene.vert"},
                {gl::Stage::Fragment, "passes/gbuffer/gbuffer.frag"}},
               "", "gbuffer") {}

void GBufferPass::setup(const FrameContext& c) {
  const glm::ivec2 size{c.camera.width, c.camera.height};
  if (size != mSize) {
    mSize = size;
    mDepth = gl::Texture(gl::Format::Depth32F, size.x, size.y, 0, gl::Filter::Nearest, "gbuffer.zbuffer");
  }
}

void GBufferPass::execute(const FrameContext& c) {
  std::vector<const gl::Texture*> colours;
  for (const char* name : kOutputs) colours.push_back(&c.resources.get(name));
  const gl::Framebuffer& fb = mFramebuffer.get(colours, &mDepth, "gbuffer");
  fb.bind();
  gl::setViewport(0, 0, mSize.x, mSize.y);
  for (int i = 0; i < int(colours.size()); ++i) gl::clearColor(fb, i, glm::vec4(0.0f));
  gl::clearDepth(fb, 1.0f);
  gl::setDepth(gl::DepthTest::Less, true);
  gl::setCull(gl::Cull::None);  // walls are single quads seen from either side
  mProgram.use();
  mProgram.set("uViewProjection", c.camera.viewProjection);
  c.gpuScene.drawWithMaterials(mProgram);
}

}  // namespace ml
