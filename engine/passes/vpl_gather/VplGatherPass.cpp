#include "passes/vpl_gather/VplGatherPass.h"

#include <cmath>

#include "gl/State.h"
#include "passes/common/VplSlots.h"
#include "passes/common/GpuScene.h"
#include "passes/common/MediaBindings.h"
#include "passes/common/VplVisibility.h"
#include "passes/common/Predicates.h"
#include "passes/shadow_exact/ShadowExactPass.h"
#include "passes/vpl_gather/GatherHierarchy.h"
#include "shared/Bindings.h"
#include "shared/Ism.h"
#include "shared/Views.h"
#include "shared/Vpl.h"

namespace ml {

PassDescriptor VplGatherPass::describe() {
  PassDescriptor d;
  d.name = "vpl_gather";
  d.summary = "per pixel Σ ρ/π Φ_i/π min(G, b) V and the clamped-away max(G − b, 0) part (interleaved sampling + "
              "geometry-aware blur)";
  d.create = [] { return std::make_unique<VplGatherPass>(); };
  d.registerSettings = [](PropertyRegistry& r, const PassRegistry&) { registerSettings(r); };
  d.enabled = indirectLightEnabled;
  d.inputs = {{"gbuffer.position"}, {"gbuffer.normal"}, {"gbuffer.albedo"}, {"gbuffer.depth"},
              {"vpl_sample.vpls", ResourceKind::Buffer, false, Access::Storage}};
  for (const InputDesc& in : vplVisibilityInputs()) d.inputs.push_back(in);
  for (const InputDesc& in : mediumGridInputs()) d.inputs.push_back(in);
  for (const InputDesc& in : vplTransmittanceInputs()) d.inputs.push_back(in);
  d.outputs = {
      {"vpl_gather.indirect", ResourceKind::Texture2D, gl::Format::RGBA32F, SizeRule::screen(), "bounded indirect light",
       LayerInfo{"indirect", {"R", "G", "B", "A"},
                 "bounded indirect light from the VPLs, Σ ρ/π · Φ_i/π · min(G, b) · V (all vpl_sample.bounces "
                 "bounces); zeros when indirect light is off"},
       {{"indirect", ML_VIEW_RADIANCE, '8', "bounded indirect light"}}},
      {"vpl_gather.residual", ResourceKind::Texture2D, gl::Format::RGBA32F, SizeRule::screen(), "clamped-away part",
       LayerInfo{"residual", {"R", "G", "B", "A"},
                 "what the bound removed, Σ ρ/π · Φ_i/π · max(G − b, 0) · V; indirect(b) + residual(b) = indirect(∞)"},
       {{"residual", ML_VIEW_RADIANCE, '9', "what the bound removed"}}},
      {"vpl_gather.emitter_direct", ResourceKind::Texture2D, gl::Format::RGBA32F, SizeRule::screen(),
       "bounded direct light from emissive surfaces",
       LayerInfo{"emitter_direct", {"R", "G", "B", "A"},
                 "direct light from emissive surfaces (the emitter VPLs' share of the gather), Σ ρ/π · Φ_i/π · "
                 "min(G, b) · V over emitter VPLs; not in `direct` (spot lights) nor in `indirect`; zeros without "
                 "emitters"},
       {{"emitter_direct", ML_VIEW_RADIANCE, '2', "bounded direct light from emissive surfaces"}}},
      {"vpl_gather.level", ResourceKind::Texture2D, gl::Format::RGBA32F, SizeRule::screen(),
       "shading level and culled fraction per pixel",
       LayerInfo{"gather_level", {"R", "G", "B", "A"},
                 "R: the level of the shading hierarchy the pixel's indirect light was shaded at (0 = the pixel "
                 "itself, L = interpolated from 2^L × 2^L blocks; always 0 without vpl_gather.hierarchical; -1 "
                 "background); G: the fraction of the VPL slots (of the pixel's interleaving subset) culled for its "
                 "16×16-pixel tile (0 without vpl_gather.cull); B: 0"},
       {{"gather_level", ML_VIEW_LEVELS, '8', "the level each pixel was shaded at (grey: full resolution, then "
                                               "blue, green, yellow, red for 2, 4, 8, 16 pixels)"}}},
  };
  return d;
}

void VplGatherPass::registerSettings(PropertyRegistry& r) {
  r.addBool("vpl_gather.enabled", true, "indirect light from VPLs (off: no rsm, vpl_sample, shadow or gather pass)");
  r.addFloat("vpl_gather.bound", 4.0, 0.0, std::numeric_limits<double>::infinity(), "1/m²",
             "b: the geometry term is clamped to min(G, b) (\"inf\": no clamping); the bounding radius is 1/√b");
  r.addEnum("vpl_gather.visibility", "exact", {"exact", "ism", "none", "micro"},
            "VPL visibility: exact hemicube shadow maps (shadow_exact), imperfect shadow maps (ism), none (V = 1), or "
            "paraboloid maps micro-rendered from a point hierarchy (micro)");
  r.addInt("vpl_gather.interleave", 1, 1, 8, "pixels",
           "k: interleaved sampling over k×k pixel blocks (each pixel gathers 1/k² of the VPLs), 1 = off");
  r.addBool("vpl_gather.cull", true,
            "exact per-tile culling: per 16×16-pixel tile, skip the VPLs that cannot light any pixel of it (from the "
            "tile's position box and normal cone); changes no pixel, only saves work");
  r.addBool("vpl_gather.hierarchical", true,
            "hierarchical shading [NW10]: shade smooth regions on coarser blocks (up to "
            "vpl_gather.hierarchical_levels) and interpolate; full resolution at discontinuities");
  r.addInt("vpl_gather.hierarchical_levels", 4, 1, kGatherMaxLevels, "levels",
           "the coarsest level of hierarchical shading: blocks of 2^L × 2^L pixels");
  r.addFloat("vpl_gather.hierarchical_normal_tolerance_deg", 10.0, 0.0, 90.0, "deg",
             "hierarchical shading: a block is smooth (may be shaded as one) when it holds no discontinuity and its "
             "normals lie within this angle of its mean normal; also the test of which neighbours are on the same "
             "surface when interpolating");
  r.addFloat("vpl_gather.hierarchical_depth_tolerance", 0.005, 0.0, 1.0, "",
             "hierarchical shading: a neighbour farther than this fraction of the view distance from a pixel's (or "
             "block's) tangent plane is a discontinuity");
  r.addFloat("vpl_gather.hierarchical_refine", 0.5, 0.0, 10.0, "",
             "hierarchical shading: a shaded block is refined (its pixels go to a finer level) when interpolating "
             "there would be off by more than this fraction of its own light (per direction: second difference / 8 "
             "to its neighbours on the surface, or half the first difference where one side is another surface); "
             "0: refine everything, large: never");
  r.addFloat("vpl_gather.blur_depth_tolerance", 0.05, 0.0, 10.0, "",
             "neighbours whose view depth differs by more than this fraction are not blurred together");
  r.addFloat("vpl_gather.blur_normal_tolerance_deg", 25.0, 0.0, 180.0, "deg",
             "neighbours whose normals differ by more than this angle are not blurred together");
}

void VplGatherPass::RawTargets::resize(glm::ivec2 s, const std::string& label) {
  if (s == size) return;
  size = s;
  first = gl::Texture(gl::Format::RGBA32F, s.x, s.y, 0, gl::Filter::Nearest, label + ".bounded");
  second = gl::Texture(gl::Format::RGBA32F, s.x, s.y, 0, gl::Filter::Nearest, label + ".residual");
  third = gl::Texture(gl::Format::RGBA32F, s.x, s.y, 0, gl::Filter::Nearest, label + ".emitter");
  framebuffer = gl::Framebuffer(label);
  framebuffer.attach(first, 0);
  framebuffer.attach(second, 1);
  framebuffer.attach(third, 2);
  framebuffer.finish(3, label);
}

VplGatherPass::VplGatherPass()
    : mGather({{gl::Stage::Vertex, "common/fullscreen.vert"}, {gl::Stage::Fragment, "passes/vpl_gather/gather.frag"}},
              "", "vpl_gather"),
      mResolve({{gl::Stage::Vertex, "common/fullscreen.vert"},
                {gl::Stage::Fragment, "passes/vpl_gather/resolve.frag"}},
               "", "vpl_gather resolve") {}

bool VplGatherPass::reloadShaders() {
  bool ok = mGather.reload();
  ok = mResolve.reload() && ok;
  ok = mHierarchy.reload() && ok;
  return mCulling.reload() && ok;
}

void VplGatherPass::setup(const FrameContext& c) {
  mVisibility = c.settings.getEnum("vpl_gather.visibility");
  const glm::ivec2 size{c.camera.width, c.camera.height};
  if (c.settings.getBool("vpl_gather.hierarchical")) {
    mRaw = RawTargets();
    mHierarchy.resize(size, c.settings.getInt("vpl_gather.hierarchical_levels"),
                      c.settings.getInt("vpl_gather.interleave") > 1);
  } else {
    mRaw.resize(size, "vpl_gather.raw");
  }
  mCulling.resize(size, vplSlots(c.scene, c.settings));
}

void VplGatherPass::execute(const FrameContext& c) {
  const int k = c.settings.getInt("vpl_gather.interleave");
  const float bound = c.settings.getFloat("vpl_gather.bound");
  const bool cull = c.settings.getBool("vpl_gather.cull");
  const bool hierarchical = c.settings.getBool("vpl_gather.hierarchical");
  const int slots = vplSlots(c.scene, c.settings);
  const float depthTolerance = c.settings.getFloat("vpl_gather.blur_depth_tolerance");
  const float cosNormalTolerance =
      float(std::cos(glm::radians(double(c.settings.getFloat("vpl_gather.blur_normal_tolerance_deg")))));
  c.resources.getBuffer("vpl_sample.vpls").bindStorage(ML_BINDING_VPLS);
  if (cull) mCulling.build(c, slots);
  if (hierarchical) mHierarchy.prepare(c);
  c.resources.get("gbuffer.position").bind(ML_UNIT_GBUFFER_POSITION);
  c.resources.get("gbuffer.normal").bind(ML_UNIT_GBUFFER_NORMAL);
  c.resources.get("gbuffer.albedo").bind(ML_UNIT_GBUFFER_ALBEDO);
  c.resources.get("gbuffer.depth").bind(ML_UNIT_SOURCE);
  mGather.use();
  bindVplVisibility(c, mGather);
  bindVplTransmittance(c, mGather);
  mGather.set("uCount", slots);
  mGather.set("uBound", std::isinf(bound) ? -1.0f : bound);
  mGather.set("uInterleave", k);
  mGather.set("uHierarchical", hierarchical ? 1 : 0);
  const gl::Framebuffer& out =
      mOut.get({&c.resources.get("vpl_gather.indirect"), &c.resources.get("vpl_gather.residual"),
                &c.resources.get("vpl_gather.emitter_direct"), &c.resources.get("vpl_gather.level")},
               nullptr, "vpl_gather.out");
  if (hierarchical) {
    // Coarse to fine, each level at its own size: which texels, the gather, the blur, the refinement.
    // Interleaving at level l takes k / 2^l (at least 1): the blur then spans at most k pixels at every level, as
    // at full resolution. The full k at a coarse level would blur over k · 2^l pixels, and averaging a convex
    // falloff (near a VPL, into a corner) over such a window overestimates it: +6 % energy at k = 2 on cornell_spot.
    for (int l = mHierarchy.top(); l >= 0; --l) {
      const int kl = std::max(k >> l, 1);
      mHierarchy.needLevel(c, l, kl / 2);
      c.resources.getBuffer("vpl_sample.vpls").bindStorage(ML_BINDING_VPLS);
      mGather.use();
      mHierarchy.bindGatherLevel(l, mGather);
      mGather.set("uLevel", l);
      mGather.set("uInterleave", kl);
      mCulling.bindGather(mGather, cull, l);
      bindVplVisibility(c, mGather);
      bindVplTransmittance(c, mGather);
      gl::drawFullscreenTriangle();
      mHierarchy.scatterLevel(l);
      if (k > 1) mHierarchy.blurLevel(l, kl, depthTolerance, cosNormalTolerance);  // kl = 1: a copy
      if (l > 0) mHierarchy.splitLevel(c, l, k > 1);
    }
    mHierarchy.fillLevels(c, k > 1);
    mHierarchy.bindUpsample(c, k > 1);
    out.bind();
    gl::setViewport(0, 0, c.camera.width, c.camera.height);
    gl::drawFullscreenTriangle();
    return;
  }
  mGather.set("uLevel", 0);
  mCulling.bindGather(mGather, cull, 0);
  mHierarchy.bindListPlaceholder(mGather);
  mRaw.framebuffer.bind();
  gl::setViewport(0, 0, mRaw.size.x, mRaw.size.y);
  gl::drawFullscreenTriangle();

  mRaw.first.bind(ML_UNIT_GATHER_BOUNDED);
  mRaw.second.bind(ML_UNIT_GATHER_RESIDUAL);
  mRaw.third.bind(ML_UNIT_GATHER_EMITTER);
  mResolve.use();
  mResolve.set("uInterleave", k);
  mResolve.set("uDepthTolerance", depthTolerance);
  mResolve.set("uCosNormalTolerance", cosNormalTolerance);
  out.bind();
  gl::drawFullscreenTriangle();
}

}  // namespace ml
