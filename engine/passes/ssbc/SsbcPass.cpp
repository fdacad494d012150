#include "passes/ssbc/SsbcPass.h"

#include <algorithm>
#include <cmath>
#include <vector>

#include "gl/State.h"
#include "passes/common/Predicates.h"
#include "passes/common/VplSlots.h"
#include "shared/Views.h"
#include "shared/Bindings.h"
#include "shared/Ssbc.h"

namespace ml {

namespace {
// Levels the hierarchical integrator may start from for a window of `maxRadius` pixels (glsl startLevel()).
int startLevelFor(int maxRadius) {
  int level = 0;
  while ((2 * maxRadius + 1) > 4 * (1 << level)) ++level;
  return level;
}
int roundUp(int v, int multiple) { return (v + multiple - 1) / multiple * multiple; }
}  // namespace

PassDescriptor SsbcPass::describe() {
  PassDescriptor d;
  d.name = "ssbc";
  d.summary = "screen-space bias compensation: ssbc.iterations applications of the residual operator T_r over the "
              "G-buffer within the bounding radius, from direct + bounded indirect";
  d.create = [] { return std::make_unique<SsbcPass>(); };
  d.registerSettings = [](PropertyRegistry& r, const PassRegistry&) { registerSettings(r); };
  d.enabled = [](const Scene& scene, const Settings& s) { return indirectLightEnabled(scene, s) && needed(s); };
  // The bracket T L_e + T_b L^: direct light from the spot lights (when the scene has any), from the emitters,
  // and the bounded indirect light.
  d.inputs = {{"gbuffer.position"}, {"gbuffer.normal"}, {"gbuffer.albedo"}, {"gbuffer.depth"},
              {"direct.radiance", ResourceKind::Texture2D, true}, {"vpl_gather.indirect"},
              {"vpl_gather.emitter_direct"}};
  auto screen = [](const char* name, const char* meaning, LayerInfo layer, ViewInfo view) {
    return OutputDesc{name, ResourceKind::Texture2D, gl::Format::RGBA32F, SizeRule::screen(), meaning, layer, {view}};
  };
  d.outputs = {
      screen("ssbc.compensation", "the sum of the iterations",
             {"compensation", {"R", "G", "B", "A"},
              "screen-space bias compensation, the sum of the ssbc.iterations iterations (zeros without the pass)"},
             {"compensation", ML_VIEW_RADIANCE, 'C', "the compensation"}),
      screen("ssbc.iteration_1", "the first iteration", {"compensation_1", {"R", "G", "B", "A"}, "the first iteration alone"},
             {"compensation_1", ML_VIEW_RADIANCE, 0, "the first iteration"}),
      screen("ssbc.iteration_2", "the second iteration",
             {"compensation_2", {"R", "G", "B", "A"}, "the second iteration alone"},
             {"compensation_2", ML_VIEW_RADIANCE, 0, "the second iteration"}),
      screen("ssbc.samples", "patches per pixel of the first iteration",
             {"ssbc_samples", {"R", "G", "B", "A"},
              "R: patches integrated per pixel in the first iteration (the heat map), G: 1 where the window hit "
              "ssbc.max_radius, B: 1 where ssbc.scale > 1 and the pixel integrated at itself, A: nodes visited"},
             {"ssbc_samples", ML_VIEW_HEAT_MAP, 'N', "heat map of the patches per pixel, red where capped"}),
  };
  return d;
}

void SsbcPass::registerSettings(PropertyRegistry& r) {
  r.addInt("ssbc.iterations", 2, 0, kMaxIterations, "",
           "screen-space bias compensation: times the residual operator T_r is applied (0 = off)");
  r.addEnum("ssbc.integrator", "hierarchical", {"hierarchical", "brute"},
            "hierarchical over a G-buffer pyramid, or every pixel within the bounding radius (the reference)");
  r.addInt("ssbc.max_radius", 128, 1, 512, "pixels",
           "cap on the bounding radius on screen; beyond it nothing is integrated (heat map channel G = 1)");
  r.addFloat("ssbc.refine_ratio", 0.25, 0.0, 10.0, "",
             "hierarchical: a smooth node is one patch when its radius < this × its distance from the receiver");
  r.addBool("ssbc.cull", true,
            "hierarchical: skip a pyramid node when no point of it can have a geometry term above b from the "
            "receiver (a bound from its sphere, mean normal and normal spread); changes no pixel, only saves work");
  r.addFloat("ssbc.smooth_depth_tolerance", 0.03, 0.0, 10.0, "",
             "hierarchical: a node is not one smooth surface when its points leave its mean plane by more than this "
             "fraction of its nearest view depth (a depth step; a slanted plane is smooth)");
  r.addFloat("ssbc.smooth_normal_tolerance_deg", 15.0, 0.0, 180.0, "deg",
             "hierarchical: ... or when a child's normal is farther than this from the node's mean normal");
  r.addInt("ssbc.scale", 4, 1, 4, "pixels",
           "s: integrate at one receiver per s×s pixel block and interpolate to the pixels on the same surface "
           "(ssbc.smooth_* tolerances); pixels no receiver shares a surface with integrate at themselves; 1 = every "
           "pixel");
  r.addFloat("ssbc.scale_refine", 1.0, 0.0, 10.0, "",
             "ssbc.scale > 1: a pixel integrates at itself where its receivers' values differ by more than this "
             "fraction of the largest (0: wherever they differ at all; 1 or more: never)");
  r.addFloat("ssbc.scale_coverage", 0.5, 0.0, 1.0, "",
             "ssbc.scale > 1: the share of a pixel's bilinear weight that its receivers on the pixel's own surface "
             "must hold for it to be interpolated from them (renormalised); below it the pixel integrates at itself "
             "(1: every receiver that weighs in must lie on the pixel's surface)");
  r.addBool("ssbc.replay", true,
            "hierarchical, ssbc.iterations > 1: the iterations after the first sum the first one's recorded patches "
            "(node, level, weight) against the new radiance pyramid instead of traversing again (the traversal "
            "depends on the geometry only); changes no pixel, only saves work");
  r.addInt("ssbc.patch_pool_mib", 64, 1, 1024, "MiB",
           "ssbc.replay: the pool the patches are recorded in (8 bytes a patch, 256 reserved per receiver); "
           "receivers that find it full, or have more than 256 patches, traverse again");
  r.addInt("ssbc.scale_band", 1, 0, 4, "pixels",
           "ssbc.scale > 1: a pixel within this many pixels of another surface or of the background integrates at "
           "itself (the compensation peaks along creases; 0: only the receivers decide)");
}

bool SsbcPass::needed(const Settings& s) {
  return s.getInt("ssbc.iterations") > 0 && std::isfinite(s.getFloat("vpl_gather.bound")) &&
         s.getFloat("vpl_gather.bound") > 0.0f;
}

SsbcPass::SsbcPass()
    : mGeometry0({{gl::Stage::Vertex, "common/fullscreen.vert"},
                  {gl::Stage::Fragment, "passes/ssbc/geometry_level0.frag"}},
                 "", "ssbc geometry level 0"),
      mGeometryReduce({{gl::Stage::Vertex, "common/fullscreen.vert"},
                       {gl::Stage::Fragment, "passes/ssbc/geometry_reduce.frag"}},
                      "", "ssbc geometry reduce"),
      mRadiance0({{gl::Stage::Vertex, "common/fullscreen.vert"},
                  {gl::Stage::Fragment, "passes/ssbc/radiance_level0.frag"}},
                 "", "ssbc radiance level 0"),
      mRadianceReduce({{gl::Stage::Vertex, "common/fullscreen.vert"},
                       {gl::Stage::Fragment, "passes/ssbc/radiance_reduce.frag"}},
                      "", "ssbc radiance reduce"),
      mIntegrate({{gl::Stage::Vertex, "common/fullscreen.vert"}, {gl::Stage::Fragment, "passes/ssbc/integrate.frag"}},
                 "", "ssbc integrate"),
      mUpsample({{gl::Stage::Vertex, "common/fullscreen.vert"}, {gl::Stage::Fragment, "passes/ssbc/upsample.frag"}},
                "", "ssbc upsample"),
      mIntegrateList({{gl::Stage::Vertex, "common/fullscreen.vert"},
                      {gl::Stage::Fragment, "passes/ssbc/integrate_list.frag"}},
                     "", "ssbc integrate list"),
      mScatter({{gl::Stage::Vertex, "common/fullscreen.vert"}, {gl::Stage::Fragment, "passes/ssbc/scatter.frag"}}, "",
               "ssbc scatter"),
      mSum({{gl::Stage::Vertex, "common/fullscreen.vert"}, {gl::Stage::Fragment, "passes/ssbc/sum.frag"}}, "",
           "ssbc sum") {}

bool SsbcPass::reloadShaders() {
  bool ok = mGeometry0.reload();
  ok = mGeometryReduce.reload() && ok;
  ok = mRadiance0.reload() && ok;
  ok = mRadianceReduce.reload() && ok;
  ok = mIntegrate.reload() && ok;
  ok = mUpsample.reload() && ok;
  ok = mIntegrateList.reload() && ok;
  ok = mScatter.reload() && ok;
  return mSum.reload() && ok;
}

void SsbcPass::setup(const FrameContext& c) {
  const glm::ivec2 size{c.camera.width, c.camera.height};
  const int levels = startLevelFor(c.settings.getInt("ssbc.max_radius")) + 1;
  const int scale = c.settings.getInt("ssbc.scale");
  if (scale != mScale || size != mSize) {
    mScale = scale;
    releasePatches();
    if (scale > 1) {
      const glm::ivec2 low = (size + (scale - 1)) / scale;
      mLowColour = gl::Texture(gl::Format::RGBA32F, low.x, low.y, 0, gl::Filter::Nearest, "ssbc.low_colour");
      mLowStats = gl::Texture(gl::Format::RGBA32F, low.x, low.y, 0, gl::Filter::Nearest, "ssbc.low_stats");
      mLowTarget = gl::Framebuffer("ssbc low resolution");
      mLowTarget.attach(mLowColour, 0);
      mLowTarget.attach(mLowStats, 1);
      mLowTarget.finish(2, "ssbc low resolution");
      auto full = [&](gl::Format f, const char* label) {
        return gl::Texture(f, size.x, size.y, 0, gl::Filter::Nearest, label);
      };
      mUpColour = full(gl::Format::RGBA32F, "ssbc.interpolated");
      mUpStats = full(gl::Format::RGBA32F, "ssbc.interpolated_stats");
      mPlace = full(gl::Format::RG32F, "ssbc.place");
      mUpTarget = gl::Framebuffer("ssbc interpolated");
      mUpTarget.attach(mUpColour, 0);
      mUpTarget.attach(mUpStats, 1);
      mUpTarget.attach(mPlace, 2);
      mUpTarget.finish(3, "ssbc interpolated");
      // 4×4 blocks of consecutive list entries (common/compact.glsl).
      const glm::ivec2 compact{roundUp(size.x, ML_COMPACT_BLOCK), roundUp(size.y, ML_COMPACT_BLOCK)};
      mCompactColour =
          gl::Texture(gl::Format::RGBA32F, compact.x, compact.y, 0, gl::Filter::Nearest, "ssbc.compact");
      mCompactStats =
          gl::Texture(gl::Format::RGBA32F, compact.x, compact.y, 0, gl::Filter::Nearest, "ssbc.compact_stats");
      mCompactTarget = gl::Framebuffer("ssbc compact");
      mCompactTarget.attach(mCompactColour, 0);
      mCompactTarget.attach(mCompactStats, 1);
      mCompactTarget.finish(2, "ssbc compact");
      mList = gl::Buffer((size_t(kMaxIterations) + size_t(size.x) * size_t(size.y)) * sizeof(uint32_t), nullptr,
                         "ssbc.list");
    } else {
      for (gl::Texture* t : {&mLowColour, &mLowStats, &mUpColour, &mUpStats, &mPlace, &mCompactColour,
                             &mCompactStats})
        *t = gl::Texture();
      mLowTarget = gl::Framebuffer();
      mUpTarget = gl::Framebuffer();
      mCompactTarget = gl::Framebuffer();
      mList = gl::Buffer();
    }
  }
  if (size != mSize || levels != mLevels) {
    mSize = size;
    mLevels = levels;
    const int multiple = 1 << (levels - 1);
    mPyramidSize = {roundUp(size.x, multiple), roundUp(size.y, multiple)};
    auto pyramid = [&](const char* label) {
      return gl::Texture::createMipmapped2D(gl::Format::RGBA32F, mPyramidSize.x, mPyramidSize.y, levels, label);
    };
    mArea = pyramid("ssbc.area");
    mNormal = pyramid("ssbc.normal");
    mShape = pyramid("ssbc.shape");
    mRadiance = pyramid("ssbc.radiance");
    mGeometryLevels.clear();
    mRadianceLevels.clear();
    for (int l = 0; l < levels; ++l) {
      gl::Framebuffer g("ssbc geometry level " + std::to_string(l));
      g.attachLevel(mArea, 0, l);
      g.attachLevel(mNormal, 1, l);
      g.attachLevel(mShape, 2, l);
      g.finish(3, "ssbc geometry");
      mGeometryLevels.push_back(std::move(g));
      gl::Framebuffer r("ssbc radiance level " + std::to_string(l));
      r.attachLevel(mRadiance, 0, l);
      r.finish(1, "ssbc radiance");
      mRadianceLevels.push_back(std::move(r));
    }
    // Iterations beyond the two published ones, and the statistics beyond the first, are private.
    for (int i = 0; i < kMaxIterations; ++i) {
      Target& t = mIterations[size_t(i)];
      t.ownColour = i < kPublishedIterations ? gl::Texture()
                                             : gl::Texture(gl::Format::RGBA32F, size.x, size.y, 0, gl::Filter::Nearest,
                                                           "ssbc.iteration_" + std::to_string(i + 1));
      t.ownStats = i == 0 ? gl::Texture()
                          : gl::Texture(gl::Format::RGBA32F, size.x, size.y, 0, gl::Filter::Nearest,
                                        "ssbc.stats_" + std::to_string(i + 1));
    }
    releasePatches();
  }
  const size_t poolBytes = size_t(c.settings.getInt("ssbc.patch_pool_mib")) << 20;
  if (poolBytes != mPatchPoolBytes) {
    releasePatches();
    mPatchPoolBytes = poolBytes;
  }
  // Node coordinates are packed in 14 bits each (integrate.glsl).
  setupPatches(replayWanted(c.settings) && std::max(mPyramidSize.x, mPyramidSize.y) <= (1 << 14));
}

bool SsbcPass::replayWanted(const Settings& s) {
  return s.getBool("ssbc.replay") && s.getInt("ssbc.iterations") > 1 && s.getEnum("ssbc.integrator") == "hierarchical";
}

glm::ivec2 SsbcPass::lowSize() const {
  return mScale > 1 ? (mSize + (mScale - 1)) / mScale : glm::ivec2(0);
}

void SsbcPass::releasePatches() {
  mPatchIndex = gl::Buffer();
  mPatchPool = gl::Buffer();
  mPatchPoolEntries = 0;
}

void SsbcPass::setupPatches(bool wanted) {
  if (!wanted || patchesReady()) return;
  const glm::ivec2 low = lowSize();
  const size_t slots = size_t(low.x) * size_t(low.y) + size_t(mSize.x) * size_t(mSize.y);
  // The pool's counter is a 32-bit uint that every receiver advances by ML_SSBC_PATCH_CAP, full or not.
  if (slots * size_t(ML_SSBC_PATCH_CAP) >= (size_t(1) << 32) - size_t(ML_SSBC_PATCH_CAP)) return;
  // At most ssbc.patch_pool_mib: every receiver reserves ML_SSBC_PATCH_CAP entries; those that find the pool full
  // traverse again in the later iterations (the same result, at the traversal's cost).
  const size_t maxEntries = std::min(mPatchPoolBytes / (2 * sizeof(uint32_t)), size_t(1) << 31);
  mPatchPoolEntries = uint32_t(std::min(slots * size_t(ML_SSBC_PATCH_CAP), maxEntries));
  mPatchIndex = gl::Buffer(slots * 2 * sizeof(uint32_t), nullptr, "ssbc.patch_index");
  mPatchPool = gl::Buffer((4 + size_t(mPatchPoolEntries) * 2) * sizeof(uint32_t), nullptr, "ssbc.patch_pool");
}

SsbcPass::PatchStats SsbcPass::patchStats() const {
  PatchStats st;
  if (!mPatchesUsed || !patchesReady()) return st;
  uint32_t counter = 0;
  mPatchPool.read(0, sizeof(counter), &counter);
  st.reservedEntries = counter;
  st.poolEntries = mPatchPoolEntries;
  std::vector<uint32_t> index(mPatchIndex.size() / sizeof(uint32_t));
  mPatchIndex.read(0, mPatchIndex.size(), index.data());
  for (size_t i = 1; i < index.size(); i += 2)
    if (index[i] & ML_SSBC_PATCH_VALID) {
      ++st.recordedReceivers;
      st.recordedPatches += index[i] & ~ML_SSBC_PATCH_VALID;
    }
  return st;
}

void SsbcPass::setIntegrateUniforms(const FrameContext& c, gl::Program& p, float pixelSize, int scale) {
  p.set("uIntegrator", c.settings.getEnum("ssbc.integrator") == "brute" ? ML_SSBC_BRUTE : ML_SSBC_HIERARCHICAL);
  p.set("uBound", c.settings.getFloat("vpl_gather.bound"));
  p.set("uPixelSize", pixelSize);
  p.set("uNearPlane", c.camera.nearPlane);
  p.set("uMaxRadius", c.settings.getInt("ssbc.max_radius"));
  p.set("uLevels", mLevels);
  p.set("uRefineRatio", c.settings.getFloat("ssbc.refine_ratio"));
  p.set("uCull", c.settings.getBool("ssbc.cull") ? 1 : 0);
  p.set("uSize", mSize);
  if (scale > 0) p.set("uScale", scale);
}

const gl::Texture& SsbcPass::colour(const FrameContext& c, int i) const {
  if (i < kPublishedIterations) return c.resources.get("ssbc.iteration_" + std::to_string(i + 1));
  return mIterations[size_t(i)].ownColour;
}

const gl::Framebuffer& SsbcPass::iterationFramebuffer(const FrameContext& c, int i) {
  const gl::Texture& stats = i == 0 ? c.resources.get("ssbc.samples") : mIterations[size_t(i)].ownStats;
  return mIterations[size_t(i)].framebuffer.get({&colour(c, i), &stats}, nullptr,
                                                "ssbc iteration " + std::to_string(i + 1));
}

void SsbcPass::execute(const FrameContext& c) {
  const int iterations = c.settings.getInt("ssbc.iterations");
  // s: a pixel's size on the image plane at unit distance, from the projection's focal term (2 / (P11 · H)).
  const float pixelSize = 2.0f / (c.camera.projection[1][1] * float(mSize.y));
  c.resources.get("gbuffer.position").bind(ML_UNIT_GBUFFER_POSITION);
  c.resources.get("gbuffer.normal").bind(ML_UNIT_GBUFFER_NORMAL);
  c.resources.get("gbuffer.albedo").bind(ML_UNIT_GBUFFER_ALBEDO);
  c.resources.get("gbuffer.depth").bind(ML_UNIT_SOURCE);

  if (mScale > 1) {
    const uint32_t zeros[kMaxIterations] = {};
    mList.update(0, sizeof(zeros), zeros);
  }
  // The G-buffer pyramid (once per frame).
  for (gl::Texture* t : {&mArea, &mNormal, &mShape}) t->setLevelRange(0, mLevels - 1);
  mGeometryLevels[0].bind();
  gl::setViewport(0, 0, mPyramidSize.x, mPyramidSize.y);
  mGeometry0.use();
  mGeometry0.set("uPixelSize", pixelSize);
  mGeometry0.set("uSize", mSize);
  gl::drawFullscreenTriangle();
  mGeometryReduce.use();
  mGeometryReduce.set("uCosNormalTolerance",
                      float(std::cos(glm::radians(double(c.settings.getFloat("ssbc.smooth_normal_tolerance_deg"))))));
  mGeometryReduce.set("uDepthTolerance", c.settings.getFloat("ssbc.smooth_depth_tolerance"));
  mArea.bind(ML_UNIT_SSBC_AREA);
  mNormal.bind(ML_UNIT_SSBC_NORMAL);
  mShape.bind(ML_UNIT_SSBC_SHAPE);
  for (int l = 1; l < mLevels; ++l) {
    for (gl::Texture* t : {&mArea, &mNormal, &mShape}) t->setLevelRange(l - 1, l - 1);
    mGeometryLevels[size_t(l)].bind();
    gl::setViewport(0, 0, mPyramidSize.x >> l, mPyramidSize.y >> l);
    gl::drawFullscreenTriangle();
  }
  for (gl::Texture* t : {&mArea, &mNormal, &mShape}) t->setLevelRange(0, mLevels - 1);

  // Later iterations replay the first one's patches (the traversal depends on the geometry only).
  const bool patches = patchesReady() && replayWanted(c.settings);
  mPatchesUsed = patches;
  if (patches) {
    mPatchIndex.clearToZero();
    const uint32_t zeros[4] = {};
    mPatchPool.update(0, sizeof(zeros), zeros);
    mPatchIndex.bindStorage(ML_BINDING_SSBC_PATCH_INDEX);
    mPatchPool.bindStorage(ML_BINDING_SSBC_PATCH_POOL);
  }
  const glm::ivec2 low = lowSize();
  const unsigned pixelSlots = unsigned(low.x) * unsigned(low.y);
  auto setPatchUniforms = [&](gl::Program& p, int k) {
    p.set("uPatchMode", !patches ? ML_SSBC_PATCHES_OFF : k == 0 ? ML_SSBC_PATCHES_RECORD : ML_SSBC_PATCHES_REPLAY);
    p.set("uPatchPoolSize", mPatchPoolEntries);
  };
  for (int k = 0; k < iterations; ++k) {
    // The radiance pyramid of L_{k-1}: direct + bounded indirect first, then the previous iteration.
    mRadiance.setLevelRange(0, mLevels - 1);
    mRadianceLevels[0].bind();
    gl::setViewport(0, 0, mPyramidSize.x, mPyramidSize.y);
    mRadiance0.use();
    mRadiance0.set("uSize", mSize);
    mArea.bind(ML_UNIT_SSBC_AREA);
    if (k == 0) {
      // Inputs 0 and 1 always (a black one when there is no spot light), input 2 only with emitters, so a scene
      // without them sums the same two terms as before.
      c.resources.get("vpl_gather.indirect").bind(ML_UNIT_SSBC_INPUT);
      c.resources.get(c.resources.has("direct.radiance") ? "direct.radiance" : "vpl_gather.emitter_direct")
          .bind(ML_UNIT_SSBC_INPUT + 1);
      const bool both = c.resources.has("direct.radiance") && emitterVplCount(c.scene, c.settings) > 0;
      if (both) c.resources.get("vpl_gather.emitter_direct").bind(ML_UNIT_SSBC_INPUT + 2);
      mRadiance0.set("uInputs", both ? 3 : 2);
    } else {
      colour(c, k - 1).bind(ML_UNIT_SSBC_INPUT);
      mRadiance0.set("uInputs", 1);
    }
    gl::drawFullscreenTriangle();
    mRadianceReduce.use();
    mRadiance.bind(ML_UNIT_SSBC_RADIANCE);
    for (int l = 1; l < mLevels; ++l) {
      mRadiance.setLevelRange(l - 1, l - 1);
      mRadianceLevels[size_t(l)].bind();
      gl::setViewport(0, 0, mPyramidSize.x >> l, mPyramidSize.y >> l);
      gl::drawFullscreenTriangle();
    }
    mRadiance.setLevelRange(0, mLevels - 1);

    mArea.bind(ML_UNIT_SSBC_AREA);
    mNormal.bind(ML_UNIT_SSBC_NORMAL);
    mShape.bind(ML_UNIT_SSBC_SHAPE);
    mRadiance.bind(ML_UNIT_SSBC_RADIANCE);
    c.resources.get("gbuffer.depth").bind(ML_UNIT_SOURCE);  // the scatter of the last iteration used the unit
    if (mScale == 1) {
      iterationFramebuffer(c, k).bind();
      gl::setViewport(0, 0, mSize.x, mSize.y);
      mIntegrate.use();
      setIntegrateUniforms(c, mIntegrate, pixelSize, 1);
      setPatchUniforms(mIntegrate, k);
      mIntegrate.set("uSlotBase", 0u);
      mIntegrate.set("uSlotWidth", unsigned(mSize.x));
      gl::drawFullscreenTriangle();
    } else {
      // At one receiver per block, then to the pixels.
      mLowTarget.bind();
      gl::setViewport(0, 0, mLowColour.width(), mLowColour.height());
      mIntegrate.use();
      setIntegrateUniforms(c, mIntegrate, pixelSize, mScale);
      setPatchUniforms(mIntegrate, k);
      mIntegrate.set("uSlotBase", 0u);
      mIntegrate.set("uSlotWidth", unsigned(low.x));
      gl::drawFullscreenTriangle();
      mUpTarget.bind();
      gl::setViewport(0, 0, mSize.x, mSize.y);
      mUpsample.use();
      mUpsample.set("uSize", mSize);
      mUpsample.set("uScale", mScale);
      mUpsample.set("uCosNormalTolerance", float(std::cos(glm::radians(
                                               double(c.settings.getFloat("ssbc.smooth_normal_tolerance_deg"))))));
      mUpsample.set("uDepthTolerance", c.settings.getFloat("ssbc.smooth_depth_tolerance"));
      mUpsample.set("uRefine", c.settings.getFloat("ssbc.scale_refine"));
      mUpsample.set("uCoverage", c.settings.getFloat("ssbc.scale_coverage"));
      mUpsample.set("uBand", c.settings.getInt("ssbc.scale_band"));
      mUpsample.set("uListWidth", mCompactColour.width());
      mUpsample.set("uIteration", k);
      mLowColour.bind(ML_UNIT_SOURCE_2);
      mLowStats.bind(ML_UNIT_SSBC_INPUT);
      mList.bindStorage(ML_BINDING_SSBC_LIST);
      gl::drawFullscreenTriangle();
      gl::memoryBarrier(gl::kBarrierStorage);
      // The listed pixels, each at itself, in as many rows of the compact target as could be needed.
      mCompactTarget.bind();
      gl::setViewport(0, 0, mCompactColour.width(), mCompactColour.height());
      mIntegrateList.use();
      setIntegrateUniforms(c, mIntegrateList, pixelSize, 0);
      mIntegrateList.set("uListWidth", mCompactColour.width());
      mIntegrateList.set("uIteration", k);
      setPatchUniforms(mIntegrateList, k);
      mIntegrateList.set("uSlotBase", pixelSlots);
      mArea.bind(ML_UNIT_SSBC_AREA);
      mNormal.bind(ML_UNIT_SSBC_NORMAL);
      gl::drawFullscreenTriangle();
      iterationFramebuffer(c, k).bind();
      gl::setViewport(0, 0, mSize.x, mSize.y);
      mScatter.use();
      mUpColour.bind(ML_UNIT_SOURCE);
      mUpStats.bind(ML_UNIT_SOURCE_2);
      mPlace.bind(ML_UNIT_SSBC_INPUT);
      mCompactColour.bind(ML_UNIT_SSBC_AREA);
      mCompactStats.bind(ML_UNIT_SSBC_NORMAL);
      gl::drawFullscreenTriangle();
    }
    if (patches && k == 0) gl::memoryBarrier(gl::kBarrierStorage);  // the recorded patches, for the replays
  }
  for (int k = iterations; k < kMaxIterations; ++k) {
    const gl::Framebuffer& fb = iterationFramebuffer(c, k);
    gl::clearColor(fb, 0, glm::vec4(0.0f, 0.0f, 0.0f, 1.0f));
    gl::clearColor(fb, 1, glm::vec4(0.0f));
  }

  mSumFramebuffer.get({&c.resources.get("ssbc.compensation")}, nullptr, "ssbc sum").bind();
  gl::setViewport(0, 0, mSize.x, mSize.y);
  mSum.use();
  mSum.set("uCount", iterations);
  for (int i = 0; i < kMaxIterations; ++i) colour(c, i).bind(unsigned(ML_UNIT_SSBC_ITERATION_FIRST + i));
  gl::drawFullscreenTriangle();
}

}  // namespace ml
