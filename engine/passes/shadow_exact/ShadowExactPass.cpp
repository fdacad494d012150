#include "passes/shadow_exact/ShadowExactPass.h"

#include <algorithm>
#include <cmath>

#include "core/Error.h"
#include "gl/State.h"
#include "passes/common/VplSlots.h"
#include "passes/common/GpuScene.h"
#include "passes/common/Predicates.h"
#include "shared/Vpl.h"

namespace ml {

namespace {
// VPLs per instanced draw: bounds the primitives one draw produces (llvmpipe queues a whole draw's binned
// triangles before rasterising them).
constexpr int kVplsPerBatch = 1024;
}  // namespace

ShadowAtlasLayout shadowAtlasLayout(int vpls, int resolution, int maxSize) {
  ShadowAtlasLayout l;
  l.resolution = resolution;
  const int tiles = std::max(1, vpls) * ML_VPL_SHADOW_FACES;
  const int maxColumns = std::max(1, maxSize / resolution);
  l.columns = std::min(maxColumns, int(std::ceil(std::sqrt(double(tiles)))));
  l.rows = (tiles + l.columns - 1) / l.columns;
  if (l.rows * resolution > maxSize)
    throw InputError("", "shadow_exact.resolution",
                     std::to_string(vpls) + " VPLs with " + std::to_string(ML_VPL_SHADOW_FACES) + " faces of " +
                         std::to_string(resolution) + "² texels do not fit in a " + std::to_string(maxSize) + "² atlas; lower "
                         "shadow_exact.resolution or vpl_sample.count");
  return l;
}

PassDescriptor ShadowExactPass::describe() {
  PassDescriptor d;
  d.name = "shadow_exact";
  d.summary = "a hemicube of five 90° depth maps per VPL from the real triangles, all VPLs in one atlas";
  d.create = [] { return std::make_unique<ShadowExactPass>(); };
  d.registerSettings = [](PropertyRegistry& r, const PassRegistry&) { registerSettings(r); };
  d.enabled = [](const Scene& scene, const Settings& s) {
    return indirectLightEnabled(scene, s) && s.getEnum("vpl_gather.visibility") == "exact";
  };
  d.inputs = {{"vpl_sample.vpls", ResourceKind::Buffer, false, Access::Storage}};
  d.outputs = {{"shadow_exact.atlas", ResourceKind::Texture2D, gl::Format::Depth32F,
                SizeRule::byPass("5 faces of shadow_exact.resolution² per VPL, as square as fits GL_MAX_TEXTURE_SIZE"),
                "linear distance / scene diameter", std::nullopt, {}}};
  return d;
}

void ShadowExactPass::registerSettings(PropertyRegistry& r) {
  r.addInt("shadow_exact.resolution", 32, 4, 512, "texels", "width and height of each of a VPL's five hemicube faces");
  r.addFloat("shadow_exact.bias", 0.005, 0.0, 1.0, "m",
             "distance subtracted from the receiver's distance to the VPL before the comparison");
  r.addFloat("shadow_exact.normal_offset", 1.0, 0.0, 16.0, "texels",
             "receiver moved along its normal by this many texel footprints (at its distance) before the lookup");
}

ShadowExactPass::ShadowExactPass()
    : mProgram({{gl::Stage::Vertex, "passes/shadow_exact/shadow_exact.vert"},
                {gl::Stage::Fragment, "passes/shadow_exact/shadow_exact.frag"}},
               "", "shadow_exact") {}

void ShadowExactPass::setup(const FrameContext& c) {
  const int vpls = vplSlots(c.scene, c.settings);
  const int resolution = c.settings.getInt("shadow_exact.resolution");
  if (vpls != mVpls || resolution != mLayout.resolution) {
    mLayout = shadowAtlasLayout(vpls, resolution, gl::maxTextureSize());
    mVpls = vpls;
    mAtlas = gl::Texture(gl::Format::Depth32F, mLayout.width(), mLayout.height(), 0, gl::Filter::Nearest,
                         "shadow_exact.atlas");
    mFramebuffer = gl::Framebuffer("shadow_exact");
    mFramebuffer.attachDepth(mAtlas);
    mFramebuffer.finish(0, "shadow_exact");
  }
  c.resources.put("shadow_exact.atlas", &mAtlas);
}

void ShadowExactPass::execute(const FrameContext& c) {
  c.resources.getBuffer("vpl_sample.vpls").bindStorage(ML_BINDING_VPLS);
  mFramebuffer.bind();
  gl::clearDepth(mFramebuffer, 1.0f);
  gl::setViewport(0, 0, mLayout.width(), mLayout.height());
  gl::setDepth(gl::DepthTest::Less, true);
  gl::setCull(gl::Cull::None);
  gl::setClipDistances(5);  // the tile's four sides and the near slope (shadow_exact.vert)
  mProgram.use();
  mProgram.set("uResolution", mLayout.resolution);
  mProgram.set("uAtlasColumns", mLayout.columns);
  mProgram.set("uAtlasSize", glm::vec2(mLayout.width(), mLayout.height()));
  mProgram.set("uFar", c.gpuScene.diameter());
  for (int first = 0; first < mVpls; first += kVplsPerBatch) {
    mProgram.set("uFirstVpl", first);
    c.gpuScene.drawInstanced(std::min(kVplsPerBatch, mVpls - first) * ML_VPL_SHADOW_FACES);
  }
  gl::setClipDistances(0);
}

}  // namespace ml
