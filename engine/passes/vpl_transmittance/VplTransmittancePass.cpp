#include "passes/vpl_transmittance/VplTransmittancePass.h"

#include "core/Error.h"
#include "gl/State.h"
#include "passes/common/MediaBindings.h"
#include "passes/common/VplSlots.h"
#include "passes/ism/IsmMath.h"
#include "shared/Bindings.h"
#include "shared/Media.h"
#include "shared/Vpl.h"

namespace ml {

PassDescriptor VplTransmittancePass::describe() {
  PassDescriptor d;
  d.name = "vpl_transmittance";
  d.summary = "per VPL a paraboloid tile of the medium's optical depth (six nodes inside the grid's box per "
              "direction), for the VPL gathers' transmittance";
  d.create = [] { return std::make_unique<VplTransmittancePass>(); };
  d.registerSettings = [](PropertyRegistry& r, const PassRegistry&) {
    // Measured on cornell_smoke at 128² (llvmpipe, one run, interleaved): the atlas's bilinear lookup (8 2D
    // fetches) made vpl_gather 9-33 % slower than marching 8 samples of the coarse 3D mip, and with 16² tiles it
    // was less accurate (MediaVplGpu: 14 % against the quadrature where a small box's faces cut across texels,
    // 4 % at 64², march 2.5 %). A GPU's texture units may rank them the other way: both stay, march is default.
    r.addEnum("media.vpl_transmittance", "march", {"march", "atlas"},
              "the medium between a VPL and its receivers (vpl_gather, media_vpl, media_compensation): marched through "
              "the coarse grid for every connection, or looked up in the vpl_transmittance atlas");
    r.addInt("media.vpl_transmittance_tile", 16, 4, 64, "texels",
             "media.vpl_transmittance = atlas: width and height of each VPL's paraboloid tile");
  };
  d.enabled = [](const Scene& scene, const Settings& s) {
    return indirectLightEnabled(scene, s) && !scene.media.empty() && s.getEnum("media.vpl_transmittance") == "atlas";
  };
  d.inputs = {{"vpl_sample.vpls", ResourceKind::Buffer, false, Access::Storage}};
  for (InputDesc in : mediumGridInputs()) {
    in.optional = false;
    d.inputs.push_back(in);
  }
  d.outputs = {
      {"vpl_transmittance.a", ResourceKind::Texture2D, gl::Format::RGBA32F,
       SizeRule::byPass("media.vpl_transmittance_tile² per VPL slot, the ism atlas layout"),
       "per texel: the ray's interval in the grid's box (t0, t1) and optical depth at 1/6, 2/6 of it", std::nullopt,
       {}},
      {"vpl_transmittance.b", ResourceKind::Texture2D, gl::Format::RGBA32F,
       SizeRule::byPass("as vpl_transmittance.a"), "optical depth at 3/6 .. 6/6 of the interval", std::nullopt, {}},
  };
  return d;
}

VplTransmittancePass::VplTransmittancePass()
    : mBuild({{gl::Stage::Vertex, "common/fullscreen.vert"},
              {gl::Stage::Fragment, "passes/vpl_transmittance/build.frag"}},
             "", "vpl_transmittance") {}

void VplTransmittancePass::setup(const FrameContext& c) {
  const int slots = vplSlots(c.scene, c.settings);
  const int tile = c.settings.getInt("media.vpl_transmittance_tile");
  if (slots != mSlots || tile != mTile || !mA.id()) {
    const auto layout = ism::atlasLayout(slots, tile, gl::maxTextureSize());
    if (!layout)
      throw InputError("", "media.vpl_transmittance_tile",
                       std::to_string(slots) + " VPL tiles of " + std::to_string(tile) + "² texels do not fit in a " +
                           std::to_string(gl::maxTextureSize()) +
                           "² atlas; lower media.vpl_transmittance_tile or vpl_sample.count");
    mSlots = slots;
    mTile = tile;
    mColumns = layout->columns;
    mA = gl::Texture(gl::Format::RGBA32F, layout->width(), layout->height(), 0, gl::Filter::Nearest,
                     "vpl_transmittance.a");
    mB = gl::Texture(gl::Format::RGBA32F, layout->width(), layout->height(), 0, gl::Filter::Nearest,
                     "vpl_transmittance.b");
    mFramebuffer = gl::Framebuffer("vpl_transmittance");
    mFramebuffer.attach(mA, 0);
    mFramebuffer.attach(mB, 1);
    mFramebuffer.finish(2, "vpl_transmittance");
  }
  c.resources.put("vpl_transmittance.a", &mA);
  c.resources.put("vpl_transmittance.b", &mB);
}

void VplTransmittancePass::execute(const FrameContext& c) {
  c.resources.getBuffer("vpl_sample.vpls").bindStorage(ML_BINDING_VPLS);
  mBuild.use();
  bindMediumGrid(c, mBuild);
  mBuild.set("uCount", mSlots);
  mBuild.set("uTile", mTile);
  mBuild.set("uColumns", mColumns);
  mFramebuffer.bind();
  gl::setViewport(0, 0, mA.width(), mA.height());
  gl::drawFullscreenTriangle();
}

}  // namespace ml
