#include "passes/media_vpl/MediaVplPass.h"

#include <cmath>

#include "passes/common/MediaBindings.h"
#include "passes/common/VplSlots.h"
#include "passes/common/VplVisibility.h"
#include "shared/Views.h"
#include "shared/Vpl.h"

namespace ml {

PassDescriptor MediaVplPass::describe() {
  PassDescriptor d;
  d.name = "media_vpl";
  d.summary = "multiple scattering in the medium from all VPLs, Σ σ_s p Φ_i I_i τ V min(1/d², b), at low resolution "
              "with interleaved VPL subsets, and its clamped-away part";
  d.create = [] { return std::make_unique<MediaVplPass>(); };
  d.registerSettings = [](PropertyRegistry& r, const PassRegistry&) {
    r.addBool("media_vpl.enabled", true,
              "scenes with a medium: media VPLs from random walks (vpl_sample) and the VPLs' light scattered in the "
              "medium (media_vpl, media_compensation); off: the medium has single scattering only");
    r.addInt("media_vpl.scale", 4, 1, 16, "pixels",
             "the medium's VPL light is gathered at 1/scale of the screen resolution on each axis, then upsampled "
             "(multiple scattering is smooth)");
    r.addInt("media_vpl.interleave", 2, 1, 8, "texels",
             "k: each low-resolution texel of a k×k block gathers 1/k² of the VPL slots (the upsample averages the "
             "block)");
    r.addFloat("media_vpl.step", 4.0, 0.25, 64.0, "voxels", "camera-ray step of the VPL gather in the medium");
    r.addFloat("media_vpl.depth_tolerance", 0.05, 0.0, 10.0, "",
               "the upsample weights down low-resolution texels whose camera ray is longer or shorter by more than "
               "this fraction");
  };
  d.enabled = mediaVplsEnabled;
  d.inputs = {{"gbuffer.position"}, {"vpl_sample.vpls", ResourceKind::Buffer, false, Access::Storage}};
  for (const InputDesc& in : vplVisibilityInputs()) d.inputs.push_back(in);
  for (const InputDesc& in : vplTransmittanceInputs()) d.inputs.push_back(in);
  for (InputDesc in : mediumGridInputs()) {
    in.optional = false;
    d.inputs.push_back(in);
  }
  d.outputs = {
      {"media_vpl.radiance", ResourceKind::Texture2D, gl::Format::RGBA32F, SizeRule::screen(),
       "bounded multiple scattering from the VPLs",
       LayerInfo{"media_multiple", {"R", "G", "B", "A"},
                 "the VPLs' light scattered in the medium toward the camera, ∫ T_cam σ_s Σ_i p Φ_i I_i τ V "
                 "min(1/d², b) dt (surface and media VPLs; I_i = cos θ/π or p(θ))"},
       {{"media_multiple", ML_VIEW_RADIANCE, 'F', "the medium's VPL light: multiple scattering (bounded), residual, compensation, its heat map"}}},
      {"media_vpl.residual", ResourceKind::Texture2D, gl::Format::RGBA32F, SizeRule::screen(),
       "what the bound removed in the medium",
       LayerInfo{"media_residual", {"R", "G", "B", "A"},
                 "the same integral with max(1/d² − b, 0): media_multiple(b) + media_residual(b) = media_multiple(∞); "
                 "not in combined (media_compensation estimates it without the VPLs' spikes)"},
       {{"media_residual", ML_VIEW_RADIANCE, 'F', "what the bound removed in the medium"}}},
  };
  return d;
}

MediaVplPass::MediaVplPass()
    : mGather({{gl::Stage::Vertex, "common/fullscreen.vert"}, {gl::Stage::Fragment, "passes/media_vpl/gather.frag"}},
              "", "media_vpl gather"),
      mUpsample({{gl::Stage::Vertex, "common/fullscreen.vert"},
                 {gl::Stage::Fragment, "passes/media_vpl/upsample.frag"}},
                "", "media_vpl upsample") {}

void MediaVplPass::setup(const FrameContext& c) {
  mLow.resize({c.camera.width, c.camera.height}, c.settings.getInt("media_vpl.scale"), "media_vpl");
}

void MediaVplPass::execute(const FrameContext& c) {
  const int scale = c.settings.getInt("media_vpl.scale");
  const int k = c.settings.getInt("media_vpl.interleave");
  bindMediaGather(c, mGather, "media_vpl.step");
  mLow.bindForGather();
  gl::drawFullscreenTriangle();
  mLow.upsample(c, mUpsample, c.resources.get("media_vpl.radiance"), c.resources.get("media_vpl.residual"), scale, k,
                c.settings.getFloat("media_vpl.depth_tolerance"), "media_vpl out");
}

}  // namespace ml
