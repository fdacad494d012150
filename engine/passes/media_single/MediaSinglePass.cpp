#include "passes/media_single/MediaSinglePass.h"

#include <algorithm>
#include <cstdint>
#include <string>

#include "core/Error.h"
#include "gl/State.h"
#include "passes/common/MediaBindings.h"
#include "shared/Lights.h"
#include "shared/Views.h"

namespace ml {

namespace {
// epipolar: a radiance change refines an interval when it exceeds epipolar.threshold times the larger end, but
// never less than this fraction of the light's brightest level-0 sample (regions near black would refine their
// noise). Measured on cornell_smoke (then with 16-sample initial intervals): 0.1 left a halo of 1e-4-level values
// around the plume, linear across the intervals its fringe falls off in, that HDR-FLIP reads as an error of ~1 where the wall behind is
// black (mean FLIP of media_single 0.024 at 512²); 1e-4 removes it (0.011) for 8 % more marched samples.
constexpr float kRadianceFloor = 1e-4f;
// A level's candidates are indexed in an R32F texture (exact integers up to 2^24) and marched from a list
// ML_EPIPOLAR_COMPACT_WIDTH entries a row.
constexpr int kMaxCandidates = 1 << 24;

// The spot lights the renderer's Lights block holds.
int spotLightCount(const Scene& scene) { return int(std::min<size_t>(scene.lights.size(), ML_MAX_SPOT_LIGHTS)); }
}  // namespace

PassDescriptor MediaSinglePass::describe() {
  PassDescriptor d;
  d.name = "media_single";
  d.summary = "single scattering of the spot lights along camera rays to the first surface, and T_cam";
  d.create = [] { return std::make_unique<MediaSinglePass>(); };
  // The defaults are measured (scripts/bench_media.py, cornell_smoke on llvmpipe): lines and samples that keep the
  // composited picture within mean FLIP 0.02 of brute force (0.006) with media_single about 5x faster at 512²
  // (4.6-6.7x over runs on a shared machine; 10x at 1024²). Refining by value pays little inside a heterogeneous
  // plume, whose refined samples are the expensive ones (threshold 0.8: 3.9-5.6x for 1 % less FLIP), but it must
  // catch jumps: without it (threshold 1) a light inside the medium, whose rays near it carry ~1/d², is smeared
  // over the samples around its epipole (144x brute force's energy at 96², MediaEpipolarTest); 0.95 refines where
  // one end is below 5 % of the other.
  d.registerSettings = [](PropertyRegistry& r, const PassRegistry&) {
    r.addInt("epipolar.slices", 128, 16, 2048, "lines",
             "media.integrator = epipolar: epipolar lines per spot light (exit points spread evenly over the "
             "screen border that rays from the epipole leave through)");
    r.addInt("epipolar.samples", 256, 16, 4096, "samples",
             "samples per epipolar line (never closer than a pixel: short lines are elongated past the border)");
    r.addInt("epipolar.initial_step", 4, 1, ML_EPIPOLAR_MAX_STEP, "samples",
             "every k-th sample of a line (and its last) is ray-marched; the intervals between are refined by "
             "halving");
    r.addFloat("epipolar.threshold", 0.95, 0.0, 10.0, "",
               "an interval is refined (its midpoint marched) where the in-scattering of its ends differs by more "
               "than this fraction of the larger, or T_cam by more than this (1 or more: only depth breaks refine)");
    r.addFloat("epipolar.depth_threshold", 0.1, 0.0, 10.0, "",
               "neighbouring samples whose view depths differ by more than this fraction are across a "
               "discontinuity: never interpolated between, and not filtered into a pixel of the other depth");
  };
  d.enabled = [](const Scene& scene, const Settings&) { return !scene.media.empty(); };
  d.inputs = {{"gbuffer.position"}, {"gbuffer.depth"}, {"light_shadow.distance", ResourceKind::Texture2DArray, true}};
  for (InputDesc& in : mediumInputs()) {
    if (in.name != "avsm.nodes") in.optional = false;  // the medium itself is required here
    d.inputs.push_back(in);
  }
  d.outputs = {
      {"media_single.radiance", ResourceKind::Texture2D, gl::Format::RGBA32F, SizeRule::screen(),
       "single scattering along camera rays",
       LayerInfo{"media_single", {"R", "G", "B", "A"},
                 "single scattering of the spot lights in the medium along each camera ray to the first surface, "
                 "∫ T_cam σ_s p I f T_light V / d² dt"},
       {{"media_single", ML_VIEW_RADIANCE, 'O', "single scattering in the medium"}}},
      {"media_single.transmittance", ResourceKind::Texture2D, gl::Format::RGBA32F, SizeRule::screen(),
       "camera transmittance to the first surface",
       LayerInfo{"transmittance", {"R", "G", "B"},
                 "T_cam: the medium's transmittance from the camera to the first surface (grey); composite multiplies "
                 "the surface light by it"},
       {{"transmittance", ML_VIEW_RADIANCE, 'U', "camera transmittance"}}},
      {"media_single.epipolar_samples", ResourceKind::Texture2D, gl::Format::RGBA8, SizeRule::screen(),
       "media.integrator = epipolar: where the samples of the epipolar lines are",
       std::nullopt,
       {{"epipolar_samples", ML_VIEW_RADIANCE, 0,
         "epipolar samples: interpolated dark blue, marched yellow (initial), red (refined), green (depth break); "
         "fixed-up pixels purple (black with media.integrator = brute)"}}},
  };
  return d;
}

MediaSinglePass::MediaSinglePass()
    : mBrute({{gl::Stage::Vertex, "common/fullscreen.vert"}, {gl::Stage::Fragment, "passes/media_single/brute.frag"}},
             "", "media_single brute"),
      mLineGeometryProgram({{gl::Stage::Vertex, "common/fullscreen.vert"},
                            {gl::Stage::Fragment, "passes/media_single/epipolar_lines.frag"}},
                           "", "media_single epipolar lines"),
      mMarch({{gl::Stage::Vertex, "common/fullscreen.vert"},
              {gl::Stage::Fragment, "passes/media_single/epipolar_march.frag"}},
             "", "media_single epipolar march"),
      mMax({{gl::Stage::Vertex, "common/fullscreen.vert"},
            {gl::Stage::Fragment, "passes/media_single/epipolar_max.frag"}},
           "", "media_single epipolar max"),
      mRefine({{gl::Stage::Vertex, "common/fullscreen.vert"},
               {gl::Stage::Fragment, "passes/media_single/epipolar_refine.frag"}},
              "", "media_single epipolar refine"),
      mResolve({{gl::Stage::Vertex, "common/fullscreen.vert"},
                {gl::Stage::Fragment, "passes/media_single/epipolar_resolve.frag"}},
               "", "media_single epipolar resolve"),
      mInterpolate({{gl::Stage::Vertex, "common/fullscreen.vert"},
                    {gl::Stage::Fragment, "passes/media_single/epipolar_interpolate.frag"}},
                   "", "media_single epipolar interpolate"),
      mUnwarp({{gl::Stage::Vertex, "common/fullscreen.vert"},
               {gl::Stage::Fragment, "passes/media_single/epipolar_unwarp.frag"}},
              "", "media_single epipolar unwarp"),
      mPoints({{gl::Stage::Vertex, "passes/media_single/epipolar_points.vert"},
               {gl::Stage::Fragment, "passes/media_single/epipolar_points.frag"}},
              "", "media_single epipolar points") {}

bool MediaSinglePass::reloadShaders() {
  bool ok = mBrute.reload();
  ok = mLineGeometryProgram.reload() && ok;
  ok = mMarch.reload() && ok;
  ok = mMax.reload() && ok;
  ok = mRefine.reload() && ok;
  ok = mResolve.reload() && ok;
  ok = mInterpolate.reload() && ok;
  ok = mUnwarp.reload() && ok;
  ok = mPoints.reload() && ok;
  return ok;
}

MediaSinglePass::EpipolarLayout MediaSinglePass::epipolarLayout(const Settings& s, int lights) {
  EpipolarLayout l;
  l.slices = s.getInt("epipolar.slices");
  l.samples = s.getInt("epipolar.samples");
  l.step = std::min(s.getInt("epipolar.initial_step"), std::max(l.samples - 1, 1));
  l.lights = lights;
  l.initialColumns = (l.samples - 1 + l.step - 1) / l.step + 1;
  while ((1 << l.levels) < l.step) ++l.levels;
  return l;
}

void MediaSinglePass::allocateEpipolar(const EpipolarLayout& l) {
  if (l == mLayout && mLines.id()) return;
  const int rows = l.slices * std::max(l.lights, 1);
  if (rows > gl::maxTextureSize())
    throw InputError("", "epipolar.slices",
                     std::to_string(l.slices) + " lines for each of " + std::to_string(l.lights) +
                         " spot lights do not fit in one texture of " + std::to_string(gl::maxTextureSize()) +
                         " rows; lower epipolar.slices");
  // The last level has the most candidates.
  const int lastCandidates = (l.levels == 0 ? l.initialColumns : (l.initialColumns - 1) << (l.levels - 1)) * rows;
  if (lastCandidates > kMaxCandidates ||
      (lastCandidates + ML_EPIPOLAR_COMPACT_WIDTH - 1) / ML_EPIPOLAR_COMPACT_WIDTH > gl::maxTextureSize())
    throw InputError("", "epipolar.samples",
                     std::to_string(l.samples) + " samples on " + std::to_string(rows) +
                         " lines give more candidates than one refinement level can index; lower epipolar.samples "
                         "or epipolar.slices");
  mLayout = l;
  auto target = [](gl::Texture& texture, gl::Framebuffer& fb, gl::Format format, int width, int height,
                   const std::string& label) {
    texture = gl::Texture(format, width, height, 0, gl::Filter::Nearest, label);
    fb = gl::Framebuffer(label);
    fb.attach(texture, 0);
    fb.finish(1, label);
  };
  size_t entries = 0;
  for (int j = 0; j < ML_EPIPOLAR_MAX_LEVELS; ++j) {
    mPending[j] = gl::Texture();
    mPendingFramebuffers[j] = gl::Framebuffer();
    mCompact[j] = gl::Texture();
    mCompactFramebuffers[j] = gl::Framebuffer();
    if (j > l.levels) {
      mLevels[j] = gl::Texture();
      mLevelFramebuffers[j] = gl::Framebuffer();
      continue;
    }
    const std::string level = "media_single epipolar level " + std::to_string(j);
    const int width = j == 0 ? l.initialColumns : (l.initialColumns - 1) << (j - 1);
    target(mLevels[j], mLevelFramebuffers[j], gl::Format::RGBA32F, width, rows, level);
    const int candidates = width * rows;
    mEntryOffset[j] = int(entries);
    entries += size_t(candidates);
    target(mPending[j], mPendingFramebuffers[j], gl::Format::R32F, width, rows, level + " pending");
    target(mCompact[j], mCompactFramebuffers[j], gl::Format::RGBA32F, ML_EPIPOLAR_COMPACT_WIDTH,
           (candidates + ML_EPIPOLAR_COMPACT_WIDTH - 1) / ML_EPIPOLAR_COMPACT_WIDTH, level + " compact");
  }
  mRefineList = gl::Buffer((2 * ML_EPIPOLAR_MAX_LEVELS + std::max<size_t>(entries, 1)) * sizeof(uint32_t), nullptr,
                           "media_single epipolar refinement lists");
  mLineGeometry = gl::Texture(gl::Format::RGBA32F, 3, rows, 0, gl::Filter::Nearest, "media_single epipolar geometry");
  mLineGeometryFramebuffer = gl::Framebuffer("media_single epipolar geometry");
  mLineGeometryFramebuffer.attach(mLineGeometry, 0);
  mLineGeometryFramebuffer.finish(1, "media_single epipolar geometry");
  mRowMax = gl::Texture(gl::Format::R32F, 1, rows, 0, gl::Filter::Nearest, "media_single epipolar line max");
  mRowMaxFramebuffer = gl::Framebuffer("media_single epipolar line max");
  mRowMaxFramebuffer.attach(mRowMax, 0);
  mRowMaxFramebuffer.finish(1, "media_single epipolar line max");
  mLightMax = gl::Texture(gl::Format::R32F, std::max(l.lights, 1), 1, 0, gl::Filter::Nearest,
                          "media_single epipolar light max");
  mLightMaxFramebuffer = gl::Framebuffer("media_single epipolar light max");
  mLightMaxFramebuffer.attach(mLightMax, 0);
  mLightMaxFramebuffer.finish(1, "media_single epipolar light max");
  mLines = gl::Texture(gl::Format::RGBA32F, l.samples, rows, 0, gl::Filter::Linear, "media_single epipolar lines");
  mSampleInfo = gl::Texture(gl::Format::RG32F, l.samples, rows, 0, gl::Filter::Nearest,
                            "media_single epipolar sample info");
  mLinesFramebuffer = gl::Framebuffer("media_single epipolar lines");
  mLinesFramebuffer.attach(mLines, 0);
  mLinesFramebuffer.attach(mSampleInfo, 1);
  mLinesFramebuffer.finish(2, "media_single epipolar lines");
}

void MediaSinglePass::setup(const FrameContext& c) {
  if (c.settings.getEnum("media.integrator") == "epipolar")
    allocateEpipolar(epipolarLayout(c.settings, spotLightCount(c.scene)));
}

void MediaSinglePass::bindCommon(const FrameContext& c, gl::Program& program) {
  program.use();
  bindMedium(c, program);
  const bool shadows = c.resources.has("light_shadow.distance");
  if (shadows) c.resources.get("light_shadow.distance").bind(ML_UNIT_SHADOW_DISTANCE);
  program.set("uSurfaceShadows", shadows ? 1 : 0);
  program.set("uShadowBias", c.settings.getFloat("direct.shadow_bias"));
}

void MediaSinglePass::setEpipolarUniforms(const FrameContext& c, gl::Program& program) const {
  program.use();
  program.set("uSlices", mLayout.slices);
  program.set("uSamples", mLayout.samples);
  program.set("uInitialStep", mLayout.step);
  program.set("uLevelCount", mLayout.levels);
  program.set("uDepthThreshold", c.settings.getFloat("epipolar.depth_threshold"));
}

void MediaSinglePass::clearSamplesView(const FrameContext& c) {
  const gl::Framebuffer& fb = mSamplesTarget.get({&c.resources.get("media_single.epipolar_samples")}, nullptr,
                                                 "media_single epipolar samples");
  gl::clearColor(fb, 0, glm::vec4(0.0f, 0.0f, 0.0f, 1.0f));
}

void MediaSinglePass::brute(const FrameContext& c) {
  c.resources.get("gbuffer.position").bind(ML_UNIT_GBUFFER_POSITION);
  bindCommon(c, mBrute);
  mBrute.set("uStep", c.settings.getFloat("media.step"));
  mBrute.set("uJitter", c.settings.getBool("media.jitter") ? 1 : 0);
  const gl::Texture& radiance = c.resources.get("media_single.radiance");
  mTarget.get({&radiance, &c.resources.get("media_single.transmittance")}, nullptr, "media_single").bind();
  gl::setViewport(0, 0, radiance.width(), radiance.height());
  gl::drawFullscreenTriangle();
}

void MediaSinglePass::epipolar(const FrameContext& c) {
  allocateEpipolar(epipolarLayout(c.settings, spotLightCount(c.scene)));  // a no-op unless the lights changed
  const EpipolarLayout& l = mLayout;
  const int rows = l.slices * l.lights;
  c.resources.get("gbuffer.depth").bind(ML_EPIPOLAR_UNIT_DEPTH);

  // Every line's geometry.
  setEpipolarUniforms(c, mLineGeometryProgram);
  mLineGeometryFramebuffer.bind();
  gl::setViewport(0, 0, mLineGeometry.width(), rows);
  gl::drawFullscreenTriangle();
  mLineGeometry.bind(ML_EPIPOLAR_UNIT_LINE_GEOMETRY);

  // Level 0 marches every K-th sample; each further level refines the intervals of the one before: which
  // candidates (a list per level), their marches (in list order: the lanes that march together all march), and
  // the level's texels from them.
  const uint32_t zeros[2 * ML_EPIPOLAR_MAX_LEVELS] = {};
  mRefineList.update(0, sizeof(zeros), zeros);
  mRefineList.bindStorage(ML_EPIPOLAR_BINDING_REFINE);
  bindCommon(c, mMarch);
  setEpipolarUniforms(c, mMarch);
  mMarch.set("uStep", c.settings.getFloat("media.step"));
  mMarch.set("uJitter", c.settings.getBool("media.jitter") ? 1 : 0);
  bindCommon(c, mRefine);
  setEpipolarUniforms(c, mRefine);
  mRefine.set("uThreshold", c.settings.getFloat("epipolar.threshold"));
  mRefine.set("uRadianceFloor", kRadianceFloor);
  for (int j = 0; j <= l.levels; ++j) {
    const int candidates = mPending[j].width() * rows;
    mRefine.use();
    mRefine.set("uLevelIndex", j);
    mRefine.set("uEntryOffset", mEntryOffset[j]);
    mRefine.set("uEntryCount", candidates);
    mPendingFramebuffers[j].bind();
    gl::setViewport(0, 0, mPending[j].width(), rows);
    gl::drawFullscreenTriangle();
    gl::memoryBarrier(gl::kBarrierStorage);
    mMarch.use();
    mMarch.set("uLevelIndex", j);
    mMarch.set("uEntryOffset", mEntryOffset[j]);
    mMarch.set("uEntryCount", candidates);
    mCompactFramebuffers[j].bind();
    gl::setViewport(0, 0, mCompact[j].width(), mCompact[j].height());
    gl::drawFullscreenTriangle();
    mResolve.use();
    mPending[j].bind(ML_EPIPOLAR_UNIT_PENDING);
    mCompact[j].bind(ML_EPIPOLAR_UNIT_COMPACT);
    mLevelFramebuffers[j].bind();
    gl::setViewport(0, 0, mLevels[j].width(), rows);
    gl::drawFullscreenTriangle();
    mLevels[j].bind(ML_EPIPOLAR_UNIT_LEVEL_FIRST + unsigned(j));
    if (j == 0) {  // the refinement's scale: each light's brightest level-0 sample
      setEpipolarUniforms(c, mMax);
      mMax.set("uInitialColumns", l.initialColumns);
      mMax.set("uMaxStage", 0);
      mRowMaxFramebuffer.bind();
      gl::setViewport(0, 0, 1, rows);
      gl::drawFullscreenTriangle();
      mRowMax.bind(ML_EPIPOLAR_UNIT_LIGHT_MAX);
      mMax.set("uMaxStage", 1);
      mLightMaxFramebuffer.bind();
      gl::setViewport(0, 0, l.lights, 1);
      gl::drawFullscreenTriangle();
      mLightMax.bind(ML_EPIPOLAR_UNIT_LIGHT_MAX);
    }
  }

  // Every sample of every line, then every pixel from its lines (fixing up those without a neighbour).
  setEpipolarUniforms(c, mInterpolate);
  mLinesFramebuffer.bind();
  gl::setViewport(0, 0, l.samples, rows);
  gl::drawFullscreenTriangle();
  mLines.bind(ML_EPIPOLAR_UNIT_LINES);

  mSampleInfo.bind(ML_EPIPOLAR_UNIT_SAMPLE_INFO);
  setEpipolarUniforms(c, mUnwarp);
  const gl::Texture& radiance = c.resources.get("media_single.radiance");
  const gl::Texture& transmittance = c.resources.get("media_single.transmittance");
  const gl::Texture& samples = c.resources.get("media_single.epipolar_samples");
  if (mFixUpDepth.width() != radiance.width() || mFixUpDepth.height() != radiance.height())
    mFixUpDepth = gl::Texture(gl::Format::Depth32F, radiance.width(), radiance.height(), 0, gl::Filter::Nearest,
                              "media_single epipolar fix-up");
  mUnwarpTarget.get({&radiance, &transmittance, &samples}, &mFixUpDepth, "media_single epipolar").bind();
  gl::setViewport(0, 0, radiance.width(), radiance.height());
  gl::setDepth(gl::DepthTest::Always, true);
  gl::drawFullscreenTriangle();

  // The fix-up: pixels without a neighbour (depth 1) marched as brute force does.
  c.resources.get("gbuffer.position").bind(ML_UNIT_GBUFFER_POSITION);
  bindCommon(c, mBrute);
  mBrute.set("uStep", c.settings.getFloat("media.step"));
  mBrute.set("uJitter", c.settings.getBool("media.jitter") ? 1 : 0);
  mFixUpTarget.get({&radiance, &transmittance}, &mFixUpDepth, "media_single epipolar fix-up").bind();
  gl::setDepth(gl::DepthTest::Less, false);
  gl::drawFullscreenTriangle();
  gl::setDepth(gl::DepthTest::Off, false);

  // The epipolar_samples view, when it is shown: over the fixed-up pixels the interpolated samples, then the
  // marched ones over them.
  if (!c.settings.has("tonemap.source") || c.settings.getEnum("tonemap.source") != "epipolar_samples") return;
  setEpipolarUniforms(c, mPoints);
  mSamplesTarget.get({&samples}, nullptr, "media_single epipolar samples").bind();
  gl::setViewport(0, 0, samples.width(), samples.height());
  for (int marched = 0; marched < 2; ++marched) {
    mPoints.set("uMarchedPass", marched);
    gl::drawPoints(l.samples * rows, 1.0f);
  }
}

void MediaSinglePass::execute(const FrameContext& c) {
  if (c.settings.getEnum("media.integrator") == "epipolar" && spotLightCount(c.scene) > 0) {
    epipolar(c);
  } else {
    brute(c);  // also the epipolar integrator's answer without lights: no radiance, only T_cam
    clearSamplesView(c);
  }
}

}  // namespace ml
