#include "passes/media_compensation/MediaCompensationPass.h"

#include <cmath>

#include "passes/common/GpuScene.h"
#include "passes/common/MediaBindings.h"
#include "passes/common/VplSlots.h"
#include "passes/common/VplVisibility.h"
#include "shared/Views.h"
#include "shared/Vpl.h"

namespace ml {

PassDescriptor MediaCompensationPass::describe() {
  PassDescriptor d;
  d.name = "media_compensation";
  d.summary = "approximate bias compensation in the medium [ENSD12]: new vertices inside the bounding region, "
              "transmittance and no visibility to them";
  d.create = [] { return std::make_unique<MediaCompensationPass>(); };
  d.registerSettings = [](PropertyRegistry& r, const PassRegistry&) {
    // The course's two steps are the default; up to 4 for large bounding radii (b = 1 on cornell_smoke: two
    // steps left the plume 7.5 % short of Mitsuba).
    r.addInt("media_compensation.iterations", 2, 0, 4, "",
             "compensation steps in the medium (new path vertices per camera-ray sample, T_r^1 .. T_r^n); 0: off");
    r.addEnum("media_compensation.transmittance", "march", {"march", "average"},
              "transmittance to the new vertices: marched through the coarse grid (media.coarse_level), or "
              "exp(−σ̄ t) of the locally homogeneous medium their distance was sampled from");
    // cornell_smoke at 128², b = 4, against Mitsuba (in the plume; measured with the first, point-sampled
    // estimator): step 8 left relMSE at 0.69 of the clamped frame's, step 4 at 0.43 for +4 % frame time, step 2
    // no better (0.50) at 2.7x the compensation's time. With the bounded weights step 4 gives 0.34.
    r.addFloat("media_compensation.step", 4.0, 0.25, 64.0, "voxels",
               "camera-ray step of the compensation: one chain of new vertices per step (more steps, less noise)");
    r.addInt("media_compensation.level", 1, 0, 6, "mip level",
             "the density grid's mip level the new vertices' locally homogeneous medium is read from (8 samples "
             "along the bounding radius)");
    // cornell_smoke 128², b = 4, 1024 VPLs (one run): m = 1, 4, 16 gave in-plume relMSE 5.03e-3, 5.07e-3, 5.00e-3
    // against Mitsuba and media_compensation 612, 163, 92 ms (media_vpl ~450 ms): the chains' noise is not in the
    // VPL sums. 8 keeps 32 VPL slots per vertex at 1024 VPLs (8 at 256).
    r.addInt("media_compensation.vpl_fraction", 8, 1, 64, "",
             "m: each new vertex sums the light of 1/m of its texel's VPL subset (another part at every vertex, so a "
             "camera ray still sees all of it): cheaper, noisier");
  };
  d.enabled = [](const Scene& scene, const Settings& s) {
    return mediaVplsEnabled(scene, s) && s.getInt("media_compensation.iterations") > 0;
  };
  d.inputs = {{"gbuffer.position"},
              {"vpl_sample.vpls", ResourceKind::Buffer, false, Access::Storage},
              {"light_shadow.distance", ResourceKind::Texture2DArray, true},
              {"media_vpl.radiance"}};
  for (const InputDesc& in : vplVisibilityInputs()) d.inputs.push_back(in);
  for (const InputDesc& in : vplTransmittanceInputs()) d.inputs.push_back(in);
  for (InputDesc in : mediumInputs()) {
    if (in.name != "avsm.nodes") in.optional = false;
    d.inputs.push_back(in);
  }
  d.outputs = {
      {"media_compensation.radiance", ResourceKind::Texture2D, gl::Format::RGBA32F, SizeRule::screen(),
       "the medium's compensated energy",
       LayerInfo{"media_compensation", {"R", "G", "B", "A"},
                 "approximate bias compensation in the medium: what the bound removed from the transport into the "
                 "camera rays, restored by media_compensation.iterations new vertices inside the bounding region "
                 "(in combined)"},
       {{"media_compensation", ML_VIEW_RADIANCE, 'F', "compensation in the medium"}}},
      {"media_compensation.second", ResourceKind::Texture2D, gl::Format::RGBA32F, SizeRule::screen(),
       "the second step's part of the compensation",
       LayerInfo{"media_compensation_2", {"R", "G", "B", "A"},
                 "the second compensation step alone (T_r² of what the bound leaves; part of media_compensation, "
                 "zeros with media_compensation.iterations 1)"},
       {{"media_compensation_2", ML_VIEW_RADIANCE, 'F', "the second compensation step alone"}}},
      {"media_compensation.heat", ResourceKind::Texture2D, gl::Format::RGBA16F, SizeRule::screen(),
       "share of the medium's VPL light restored by the compensation", std::nullopt,
       {{"media_compensation_heat", ML_VIEW_HEAT_MAP, 'F',
         "heat map of media_compensation / (media_compensation + media_multiple), white = all of it"}}},
  };
  return d;
}

MediaCompensationPass::MediaCompensationPass()
    : mCompensate({{gl::Stage::Vertex, "common/fullscreen.vert"},
                   {gl::Stage::Fragment, "passes/media_compensation/compensate.frag"}},
                  "", "media_compensation"),
      mUpsample({{gl::Stage::Vertex, "common/fullscreen.vert"},
                 {gl::Stage::Fragment, "passes/media_vpl/upsample.frag"}},
                "", "media_compensation upsample"),
      mHeat({{gl::Stage::Vertex, "common/fullscreen.vert"},
             {gl::Stage::Fragment, "passes/media_compensation/heat.frag"}},
            "", "media_compensation heat") {}

bool MediaCompensationPass::reloadShaders() {
  bool ok = mCompensate.reload();
  ok = mUpsample.reload() && ok;
  return mHeat.reload() && ok;
}

void MediaCompensationPass::setup(const FrameContext& c) {
  mLow.resize({c.camera.width, c.camera.height}, c.settings.getInt("media_vpl.scale"), "media_compensation");
}

void MediaCompensationPass::execute(const FrameContext& c) {
  const int scale = c.settings.getInt("media_vpl.scale");
  const int k = c.settings.getInt("media_vpl.interleave");
  bindMediaGather(c, mCompensate, "media_compensation.step");
  bindMedium(c, mCompensate);
  const bool shadows = c.resources.has("light_shadow.distance");
  if (shadows) c.resources.get("light_shadow.distance").bind(ML_UNIT_SHADOW_DISTANCE);
  mCompensate.set("uSurfaceShadows", shadows ? 1 : 0);
  mCompensate.set("uShadowBias", c.settings.getFloat("direct.shadow_bias"));
  mCompensate.set("uIterations", c.settings.getInt("media_compensation.iterations"));
  mCompensate.set("uAverage", c.settings.getEnum("media_compensation.transmittance") == "average" ? 1 : 0);
  mCompensate.set("uMaxRadius", std::max(c.gpuScene.diameter(), 1e-6f));
  mCompensate.set("uVplFraction", c.settings.getInt("media_compensation.vpl_fraction"));
  mCompensate.set("uCompensationLod", float(c.settings.getInt("media_compensation.level")));
  mLow.bindForGather();
  gl::drawFullscreenTriangle();
  gl::Texture& radiance = c.resources.get("media_compensation.radiance");
  mLow.upsample(c, mUpsample, radiance, c.resources.get("media_compensation.second"), scale, k, c.settings.getFloat("media_vpl.depth_tolerance"),
                "media_compensation out");

  radiance.bind(ML_UNIT_SOURCE);
  c.resources.get("media_vpl.radiance").bind(ML_UNIT_SOURCE_2);
  mHeat.use();
  mHeatTarget.get({&c.resources.get("media_compensation.heat")}, nullptr, "media_compensation heat").bind();
  gl::drawFullscreenTriangle();
}

}  // namespace ml
