#include "passes/vpl_sample/VplSamplePass.h"

#include <algorithm>
#include <cstring>

#include "core/Error.h"
#include "core/Log.h"
#include "gl/DriverQuirks.h"
#include "gl/State.h"
#include "passes/common/GpuScene.h"
#include "passes/common/MediaBindings.h"
#include "passes/common/ManyLightMath.h"
#include "passes/common/Predicates.h"
#include "passes/common/VplSlots.h"
#include "passes/emitters/EmitterSampling.h"
#include "passes/ism/IsmPointSet.h"
#include "scene/SpotFalloff.h"
#include "shared/Bindings.h"
#include "shared/Ism.h"
#include "shared/Micro.h"
#include "shared/Vpl.h"

namespace ml {

namespace {
constexpr int kWeightsGroup = 8;  // local size of weights.comp / pyramid.comp (x and y)
constexpr int kSampleGroup = 64;  // local size of sample.comp

int pyramidSizeFor(int resolution) {
  int s = 1;
  while (s < resolution) s *= 2;
  return s;
}
int levelsFor(int pyramidSize) {
  int levels = 1;
  while ((1 << (levels - 1)) < pyramidSize) ++levels;
  return levels;
}
size_t pyramidFloats(int pyramidSize, int layers) {
  size_t perLayer = 0;
  for (int s = pyramidSize; s >= 1; s /= 2) perLayer += size_t(s) * s;
  return perLayer * size_t(layers);
}
int groups(int n, int size) { return (n + size - 1) / size; }
}  // namespace

PassDescriptor VplSamplePass::describe() {
  PassDescriptor d;
  d.name = "vpl_sample";
  d.summary = "chooses vpl_sample.count VPLs from the RSMs (importance-sampled weight pyramids), bounce by bounce";
  d.create = [] { return std::make_unique<VplSamplePass>(); };
  d.registerSettings = [](PropertyRegistry& r, const PassRegistry&) { registerSettings(r); };
  d.enabled = indirectLightEnabled;
  // The spot lights' RSMs start paths where the scene has spot lights; the emitter VPLs where it has emitters.
  d.inputs = {{"rsm.position", ResourceKind::Texture2DArray, true},
              {"rsm.normal", ResourceKind::Texture2DArray, true},
              {"rsm.flux", ResourceKind::Texture2DArray, true},
              {"emitters.vpls", ResourceKind::Buffer, true, Access::Storage}};
  // Further bounces pass through the medium: τ between a source VPL and what its bounce RSM sees.
  for (const InputDesc& in : mediumGridInputs()) d.inputs.push_back(in);
  d.outputs = {
      {"vpl_sample.vpls", ResourceKind::Buffer, gl::Format::RGBA32F,
       SizeRule::bytes(sizeof(gpu::VplGpu) * ML_MAX_VPL_SLOTS),
       "the VPL list (shared/Vpl.h: position + bounce, normal, flux): vpl_sample.count surface VPLs bounce by bounce, "
       "then (with emitters) emitters.count emitter VPLs, then (with a medium) two slots per walk VPL",
       std::nullopt, {}, Access::Storage},
      {"vpl_sample.bounce_flux", ResourceKind::Texture2DArray, gl::Format::RGBA32F,
       SizeRule::byPass("vpl_sample.bounce_resolution² x bounce_sources layers"),
       "flux of the last further-bounce (paraboloid) RSMs", std::nullopt, {}},
  };
  return d;
}

void VplSamplePass::registerSettings(PropertyRegistry& r) {
  r.addInt("vpl_sample.count", 1024, 1, ML_MAX_VPLS, "VPLs", "virtual point lights per frame, all bounces together");
  r.addEnum("vpl_sample.strategy", "importance", {"importance", "uniform"},
            "RSM texels chosen in proportion to their flux, or uniformly among the lit ones");
  r.addInt("vpl_sample.bounces", 4, 1, 16, "",
           "light bounces the VPLs carry (1: one-bounce indirect; more: further RSMs rendered from VPLs)");
  r.addInt("vpl_sample.seed", 1, 0, 2147483647, "", "seed of the sample pattern's rotation (deterministic)");
  r.addEnum("vpl_sample.tail", "auto", {"auto", "on", "off"},
            "on: the last bounce's VPLs also carry every later bounce: their flux × 1/(1 − r), r per channel the flux "
            "ratio of the last two bounces (needs vpl_sample.bounces ≥ 2); auto: on where the previous bounce holds at "
            "least vpl_sample.bounce_sources VPLs (else r is as noisy as its few sources) and "
            "vpl_sample.bounce_visibility is not ism (imperfect bounce RSMs overcount each bounce's flux)");
  r.addFloat("vpl_sample.tail_max_ratio", 0.95, 0.0, 0.99, "",
             "vpl_sample.tail: the bounce-to-bounce flux ratio r is clamped to at most this (the tail to 1/(1 − r))");
  r.addEnum("vpl_sample.temporal", "coherent", {"coherent", "stable", "random"},
            "coherent: the same stratified pattern every frame, so VPLs slide with a moving light: first-bounce ones "
            "by one stratified warp; further-bounce ones shared among the sources in proportion to their weights "
            "(largest remainders, so a drifting weight changes few shares), each source's VPLs a prefix of one R2 "
            "sequence, so none jumps to another source; stable: fixed equal shares instead (as steady, noisier in a "
            "still); random: a new pattern every frame (vpl_sample.seed moved by the frame index), so VPLs jump");
  r.addInt("vpl_sample.bounce_sources", 64, 1, ML_MAX_BOUNCE_SOURCES, "VPLs",
           "VPLs of a bounce that render a paraboloid RSM to continue their paths into the next bounce");
  r.addInt("vpl_sample.bounce_resolution", 64, 16, 512, "texels", "width and height of each further-bounce RSM");
  r.addEnum("vpl_sample.bounce_visibility", "exact", {"exact", "ism", "micro"},
            "further-bounce RSMs rasterised from the triangles, splatted from surface points (imperfect RSMs), or "
            "micro-rendered from the point hierarchy of micro (micro.leaf_size, micro.roots)");
  r.addInt("vpl_sample.bounce_points", 8192, 256, 65536, "points",
           "bounce_visibility = ism: surface points splatted into each further-bounce RSM");
  r.addFloat("vpl_sample.bounce_cut", 3.0, 0.125, 8.0, "texels",
             "bounce_visibility = micro: an inner node of the point hierarchy spanning at most this many texels of a "
             "further-bounce RSM (half as many for a thick one) is splatted whole, as micro.cut");
  r.addInt("vpl_sample.media_count", -1, -1, ML_MAX_MEDIA_VPLS, "VPLs",
           "scenes with a medium: VPLs from random walks through it (scattering events, and surface hits after one), "
           "on top of vpl_sample.count; −1: half of vpl_sample.count");
  r.addInt("vpl_sample.media_depth", 8, 1, 32, "vertices",
           "most path vertices (bounces and scattering events) a random walk through the medium carries");
}

VplSamplePass::VplSamplePass()
    : mWeights({{gl::Stage::Compute, "passes/vpl_sample/weights.comp"}}, "", "vpl_sample weights"),
      mPyramid({{gl::Stage::Compute, "passes/vpl_sample/pyramid.comp"}}, "", "vpl_sample pyramid"),
      mSample({{gl::Stage::Compute, "passes/vpl_sample/sample.comp"}}, "", "vpl_sample sample"),
      mTail({{gl::Stage::Compute, "passes/vpl_sample/tail.comp"}}, "", "vpl_sample tail"),
      mBounceRsm({{gl::Stage::Vertex, "passes/vpl_sample/bounce_rsm.vert"},
                  {gl::Stage::Fragment, "passes/vpl_sample/bounce_rsm.frag"}},
                 "", "vpl_sample bounce RSM"),
      mBouncePoints({{gl::Stage::Vertex, "passes/vpl_sample/bounce_points.vert"},
                     {gl::Stage::Fragment, "passes/vpl_sample/bounce_points.frag"}},
                    "", "vpl_sample imperfect bounce RSM"),
      mBounceMicro({{gl::Stage::Compute, "passes/vpl_sample/bounce_micro.comp"}}, "", "vpl_sample micro bounce RSM"),
      mBounceMicroResolve({{gl::Stage::Vertex, "common/fullscreen.vert"},
                           {gl::Stage::Fragment, "passes/vpl_sample/bounce_micro.frag"}},
                          "", "vpl_sample micro bounce RSM resolve") {}

bool VplSamplePass::reloadShaders() {
  bool ok = mWeights.reload();
  ok = mPyramid.reload() && ok;
  ok = mSample.reload() && ok;
  ok = mTail.reload() && ok;
  ok = mBouncePoints.reload() && ok;
  ok = mBounceMicro.reload() && ok;
  ok = mBounceMicroResolve.reload() && ok;
  return mBounceRsm.reload() && ok;
}

void VplSamplePass::setup(const FrameContext& c) {
  const bool spots = c.resources.has("rsm.flux");
  const int rsmResolution = spots ? c.resources.get("rsm.flux").width() : 1;
  const int rsmLayers = spots ? c.resources.get("rsm.flux").layers() : 1;
  const int bounces = c.settings.getInt("vpl_sample.bounces");
  const int bounceResolution = c.settings.getInt("vpl_sample.bounce_resolution");
  // Further-bounce RSMs: for bounces beyond the first, and for the emitters' first bounce.
  const bool bounceRsms = bounces > 1 || emitterVplCount(c.scene, c.settings) > 0;
  const int bounceLayers = bounceRsms ? c.settings.getInt("vpl_sample.bounce_sources") : 1;
  const size_t floats = std::max(pyramidFloats(pyramidSizeFor(rsmResolution), rsmLayers),
                                 bounceRsms ? pyramidFloats(pyramidSizeFor(bounceResolution), bounceLayers) : 0);
  if (mPyramids.size() < floats * sizeof(float))
    mPyramids = gl::Buffer(floats * sizeof(float), nullptr, "vpl_sample weight pyramids");
  mBounce.resize(bounceResolution, bounceLayers, "vpl_sample.bounce");
  if (mShares.size() == 0) {
    const std::vector<manylight::SharedSource> none(ML_MAX_BOUNCE_SOURCES);
    static_assert(sizeof(manylight::SharedSource) == 8, "source.glsl's SourceEntry: int slot, float scale");
    mShares = gl::Buffer(none.size() * sizeof(manylight::SharedSource), none.data(), "vpl_sample sources");
  }
  c.resources.put("vpl_sample.bounce_flux", &mBounce.ownFlux());
  // The point hierarchy of micro-rendered bounce RSMs (a CPU build when the scene or its settings change).
  if (bounceRsms && c.settings.getEnum("vpl_sample.bounce_visibility") == "micro") {
    mMicro.ensure(c.scene, float(c.settings.getFloat("micro.leaf_size")) * c.gpuScene.diameter(),
                  c.settings.getInt("micro.roots"), "vpl_sample");
    mMicro.bounceNodes();  // albedo, rectangles and coverage (CPU), uploaded here rather than inside the timed pass
  }
}

void VplSamplePass::sampleFrom(const gl::Texture& position, const gl::Texture& normal, const gl::Texture& flux,
                               int layers, int count, int first, int bounce, int stream, const FrameContext& c,
                               LayerSampling sampling) {
  const int resolution = flux.width();
  const int pyramidSize = pyramidSizeFor(resolution);
  const int levels = levelsFor(pyramidSize);
  mPyramids.bindStorage(ML_BINDING_VPL_WEIGHTS);
  mShares.bindStorage(ML_BINDING_VPL_SHARES);
  c.resources.getBuffer("vpl_sample.vpls").bindStorage(ML_BINDING_VPLS);
  position.bind(ML_UNIT_RSM_POSITION);
  normal.bind(ML_UNIT_RSM_NORMAL);
  flux.bind(ML_UNIT_RSM_FLUX);

  gl::syncRenderingBeforeCompute();  // the RSM was just rendered
  mWeights.use();
  mWeights.set("uPyramidSize", pyramidSize);
  mWeights.set("uLevels", levels);
  mWeights.set("uResolution", resolution);
  mWeights.set("uUniform", c.settings.getEnum("vpl_sample.strategy") == "uniform" ? 1 : 0);
  gl::dispatchCompute(groups(pyramidSize, kWeightsGroup), groups(pyramidSize, kWeightsGroup), layers);
  gl::memoryBarrierAll();

  mPyramid.use();
  mPyramid.set("uPyramidSize", pyramidSize);
  mPyramid.set("uLevels", levels);
  for (int level = 1; level < levels; ++level) {
    const int size = pyramidSize >> level;
    mPyramid.set("uLevel", level);
    gl::dispatchCompute(groups(size, kWeightsGroup), groups(size, kWeightsGroup), layers);
    gl::memoryBarrierAll();
  }

  const manylight::BounceRandom random = manylight::bounceRandom(uint32_t(c.settings.getInt("vpl_sample.seed")), stream);
  mSample.use();
  mSample.set("uPyramidSize", pyramidSize);
  mSample.set("uLevels", levels);
  mSample.set("uLayers", layers);
  mSample.set("uCount", count);
  mSample.set("uFirst", first);
  mSample.set("uBounce", bounce);
  mSample.set("uShift", random.shift);
  // Every layer needs a VPL of its own (a stratum with none would lose its light): fewer VPLs than layers are
  // chosen by weight (execute() asks for no shares then).
  const bool strata = layers > 1 && count >= layers;
  mSample.set("uStratifyLayers", !strata ? 0 : sampling == LayerSampling::Fixed ? 1 : sampling == LayerSampling::Shared ? 2 : 0);
  gl::dispatchCompute(groups(count, kSampleGroup), 1, 1);
  gl::memoryBarrierAll();
}

// The bounce RSMs run before vpl_transmittance: they march the coarse grid (or see no medium).
void VplSamplePass::bindBounceTransmittance(const FrameContext& c, gl::Program& program) {
  const bool medium = bindMediumGrid(c, program);
  program.set("uVplTransmittance", medium ? ML_VPL_TRANSMITTANCE_MARCH : ML_VPL_TRANSMITTANCE_NONE);
}

void VplSamplePass::setSource(gl::Program& program, int s, int sources, int previousFirst, int previousCount,
                              float offset, bool fromShares) {
  // With shares the source's VPL is its table entry's, counted from the previous bounce's first.
  program.set("uSourceVpl",
              previousFirst + (fromShares ? 0 : manylight::bounceSourceIndex(s, sources, previousCount, offset)));
  program.set("uSourceShare", fromShares ? s : -1);
}

void VplSamplePass::renderBounceRsm(int sources, int previousFirst, int previousCount, float offset, bool fromShares,
                                    const FrameContext& c) {
  c.resources.getBuffer("vpl_sample.vpls").bindStorage(ML_BINDING_VPLS);
  mShares.bindStorage(ML_BINDING_VPL_SHARES);
  mBounceRsm.use();
  bindBounceTransmittance(c, mBounceRsm);
  mBounceRsm.set("uResolution", mBounce.resolution());
  mBounceRsm.set("uFar", c.gpuScene.diameter());
  mBounceRsm.set("uSourceScale", float(previousCount) / float(sources));
  gl::setViewport(0, 0, mBounce.resolution(), mBounce.resolution());
  gl::setCull(gl::Cull::None);
  gl::setClipDistances(1);
  for (int s = 0; s < mBounce.layers(); ++s) {
    mBounce.bindAndClear(s);  // leaves the depth test on (Less) with writes
    if (s >= sources) continue;
    setSource(mBounceRsm, s, sources, previousFirst, previousCount, offset, fromShares);
    c.gpuScene.drawFineWithMaterials(mBounceRsm);
  }
  gl::setClipDistances(0);
  gl::memoryBarrierAll();
}

namespace {
// Pass 1 of the imperfect RSM adds up points within this fraction of the nearest point's distance: wide enough
// for one curved or grazing surface inside a texel (the sphere keeps 99.5 % of its bounce flux at 0.1, 66 % at
// 0.02), narrow enough that a surface behind it does not count as seen.
constexpr float kBouncePointDepthTolerance = 0.1f;
}  // namespace

void VplSamplePass::sceneMoved(const FrameContext& c, const SceneChanges& changes) {
  if (changes.objects) {
    mPointScene = nullptr;
    mPowerScene = nullptr;
    if (mMicro.built()) mMicro.refit(TriangleSoup::fromScene(c.scene));
  }
  if (changes.objects || changes.media) mWalkScene = nullptr;
}

void VplSamplePass::buildBouncePoints(const FrameContext& c, int pointsPerSource, int sources) {
  if (mPointScene == &c.scene && mPointSlices == sources && mPointsPerSlice == pointsPerSource) return;
  mPointScene = &c.scene;
  mPointSlices = sources;
  mPointsPerSlice = pointsPerSource;
  const TriangleSoup soup = TriangleSoup::fromScene(c.scene);
  // Per triangle: its material's albedo and geometric normal; the total area shared by each slice's points.
  std::vector<glm::vec3> albedo, normal;
  double area = 0.0;
  for (const Mesh& mesh : c.scene.meshes) {
    for (size_t t = 0; t + 2 < mesh.indices.size(); t += 3) {
      const glm::vec3 &a = mesh.positions[mesh.indices[t]], &b = mesh.positions[mesh.indices[t + 1]],
                      &cc = mesh.positions[mesh.indices[t + 2]];
      const glm::vec3 cr = glm::cross(b - a, cc - a);
      const float len = glm::length(cr);
      area += 0.5 * double(len);
      normal.push_back(len > 0.0f ? cr / len : glm::vec3(0.0f, 0.0f, 1.0f));
      albedo.push_back(c.scene.materials[size_t(mesh.material)].albedo);
    }
  }
  const IsmPointSet set = IsmPointSet::build(soup, pointsPerSource, sources, 0x5EEDu);
  const std::vector<glm::vec4> positions = set.worldPositions(soup);
  std::vector<glm::vec4> data;
  data.reserve(positions.size() * 3);
  const float share = float(area / double(pointsPerSource));
  for (size_t i = 0; i < positions.size(); ++i) {
    const uint32_t t = set.points()[i].triangle;
    data.push_back(glm::vec4(glm::vec3(positions[i]), share));
    data.push_back(glm::vec4(normal[t], 0.0f));
    data.push_back(glm::vec4(albedo[t], 0.0f));
  }
  if (data.empty()) data.assign(3, glm::vec4(0.0f));
  mPoints = gl::Buffer(data.size() * sizeof(glm::vec4), data.data(), "vpl_sample bounce points");
}

void VplSamplePass::splatBounceRsm(int sources, int previousFirst, int previousCount, float offset, bool fromShares,
                                   const FrameContext& c) {
  const int points = c.settings.getInt("vpl_sample.bounce_points");
  buildBouncePoints(c, points, mBounce.layers());
  c.resources.getBuffer("vpl_sample.vpls").bindStorage(ML_BINDING_VPLS);
  mPoints.bindStorage(ML_BINDING_BOUNCE_POINTS);
  mShares.bindStorage(ML_BINDING_VPL_SHARES);
  mBouncePoints.use();
  bindBounceTransmittance(c, mBouncePoints);
  mBouncePoints.set("uResolution", mBounce.resolution());
  mBouncePoints.set("uFar", c.gpuScene.diameter());
  mBouncePoints.set("uSourceScale", float(previousCount) / float(sources));
  mBouncePoints.set("uDepthTolerance", kBouncePointDepthTolerance);
  gl::setViewport(0, 0, mBounce.resolution(), mBounce.resolution());
  gl::setCull(gl::Cull::None);
  for (int s = 0; s < mBounce.layers(); ++s) {
    mBounce.bindAndClear(s);
    if (s >= sources) continue;
    setSource(mBouncePoints, s, sources, previousFirst, previousCount, offset, fromShares);
    mBouncePoints.set("uFirstPoint", s * points);
    // Nearest point per texel, then every point of that nearest surface added up.
    mBouncePoints.set("uPass", 0);
    gl::setColorWrite(false);
    gl::setDepth(gl::DepthTest::Less, true);
    gl::drawPoints(points, 1.0f);
    mBouncePoints.set("uPass", 1);
    gl::setColorWrite(true);
    gl::setDepth(gl::DepthTest::LessEqual, false);
    gl::setAdditiveBlend(true);
    gl::drawPoints(points, 1.0f);
    gl::setAdditiveBlend(false);
  }
  gl::memoryBarrierAll();
}

void VplSamplePass::microBounceRsm(int sources, int previousFirst, int previousCount, float offset, bool fromShares,
                                   const FrameContext& c) {
  const int resolution = mBounce.resolution();
  const size_t texels = size_t(resolution) * size_t(resolution) * size_t(mBounce.layers());
  if (mMicroDepth.size() != texels * sizeof(uint32_t)) {
    const std::vector<float> empty(texels, float(ML_ISM_EMPTY_DEPTH));
    mMicroDepth = gl::Buffer(texels * sizeof(uint32_t), empty.data(), "vpl_sample micro bounce depth bits");
    const std::vector<uint32_t> none(texels, ML_MICRO_INNER);
    mMicroNodes = gl::Buffer(texels * sizeof(uint32_t), none.data(), "vpl_sample micro bounce nodes");
  }
  const float sourceScale = float(previousCount) / float(sources);
  c.resources.getBuffer("vpl_sample.vpls").bindStorage(ML_BINDING_VPLS);
  mShares.bindStorage(ML_BINDING_VPL_SHARES);
  mMicro.bind();
  mMicro.bindBounceNodes();
  mMicroDepth.bindStorage(ML_BINDING_ISM_DEPTH_BITS);
  mMicroNodes.bindStorage(ML_BINDING_BOUNCE_MICRO_NODES);
  const int roots = mMicro.roots();
  if (roots > 0) {
    mBounceMicro.use();
    mBounceMicro.set("uRoots", roots);
    mBounceMicro.set("uTile", resolution);
    mBounceMicro.set("uFar", c.gpuScene.diameter());
    mBounceMicro.set("uCut", float(c.settings.getFloat("vpl_sample.bounce_cut")));
    // Each layer's source VPL (spread evenly), or the source table's (shared sources).
    std::vector<int32_t> list(size_t(sources), 0);
    for (int s = 0; s < sources; ++s)
      list[size_t(s)] = previousFirst + manylight::bounceSourceIndex(s, sources, previousCount, offset);
    if (mSourceList.size() < list.size() * sizeof(int32_t))
      mSourceList = gl::Buffer(size_t(ML_MAX_BOUNCE_SOURCES) * sizeof(int32_t), nullptr, "vpl_sample bounce sources");
    mSourceList.update(0, list.size() * sizeof(int32_t), list.data());
    mSourceList.bindStorage(ML_BINDING_BOUNCE_SOURCE_LIST);
    mBounceMicro.set("uSourceVpl", previousFirst);
    mBounceMicro.set("uSourceShare", fromShares ? 0 : -1);
    // Nearest distance per texel for every source, then the node that has it.
    for (int pass = 0; pass < 2; ++pass) {
      mBounceMicro.set("uPass", pass);
      gl::dispatchCompute((roots + ML_MICRO_GROUP - 1) / ML_MICRO_GROUP, sources, 1);
      gl::memoryBarrierAll();
    }
  }
  mBounceMicroResolve.use();
  bindBounceTransmittance(c, mBounceMicroResolve);
  mBounceMicroResolve.set("uResolution", resolution);
  mBounceMicroResolve.set("uFar", c.gpuScene.diameter());
  mBounceMicroResolve.set("uSourceScale", sourceScale);
  gl::setViewport(0, 0, resolution, resolution);
  gl::setCull(gl::Cull::None);
  for (int s = 0; s < mBounce.layers(); ++s) {
    mBounce.bindAndClear(s);
    if (s >= sources) continue;
    gl::setDepth(gl::DepthTest::Always, false);
    mBounceMicroResolve.set("uLayer", s);
    setSource(mBounceMicroResolve, s, sources, previousFirst, previousCount, offset, fromShares);
    gl::drawFullscreenTriangle();
  }
  gl::memoryBarrierAll();  // the reset buffers, before the next bounce's atomics
}

void VplSamplePass::walkMedium(const FrameContext& c) {
  const int count = walkVplFirst(c.scene, c.settings);
  const int media = mediaVplCount(c.scene, c.settings);
  if (media == 0) return;
  MediaWalkOptions options;
  options.maxVpls = media;
  options.depth = c.settings.getInt("vpl_sample.media_depth");
  options.seed = uint32_t(c.settings.getInt("vpl_sample.seed"));
  // The walks depend on the scene, these settings and the lights (which may move): walk again only when one changed.
  std::vector<float> key = {float(options.maxVpls), float(options.depth), float(options.seed)};
  for (const SpotLight& l : c.scene.lights) {
    const float v[] = {l.position.x,  l.position.y,  l.position.z,  l.direction.x,   l.direction.y,  l.direction.z,
                       l.intensity.x, l.intensity.y, l.intensity.z, l.cutoffAngleDeg, l.beamWidthDeg};
    key.insert(key.end(), std::begin(v), std::end(v));
  }
  if (mWalker == nullptr || mWalkScene != &c.scene) {
    mWalker = std::make_unique<MediaWalker>(c.scene);
    mWalkScene = &c.scene;
    mWalkKey.clear();
  }
  if (key != mWalkKey) {
    mWalkKey = key;
    const MediaWalkResult walk = mWalker->walk(options);
    mWalkSlots.assign(size_t(2 * media), gpu::VplGpu{});
    int inMedium = 0;
    for (size_t i = 0; i < walk.vpls.size() && i < size_t(media); ++i) {
      const WalkVpl& v = walk.vpls[i];
      gpu::VplGpu& a = mWalkSlots[2 * i];
      a.positionBounce = glm::vec4(v.position, float(v.order));
      a.normal = glm::vec4(v.axis, v.medium ? 1.0f : 0.0f);
      a.flux = glm::vec4(v.flux, -1.0f);
      if (!v.medium) continue;
      ++inMedium;
      gpu::VplGpu& b = mWalkSlots[2 * i + 1];
      b = a;
      b.normal = glm::vec4(-v.axis, -1.0f);
    }
    logInfo("vpl_sample: ", walk.walks, " random walks through the medium left ", walk.vpls.size(), " VPLs (",
            inMedium, " in the medium) in ", int(walk.seconds * 1000.0 + 0.5), " ms");
  }
  c.resources.getBuffer("vpl_sample.vpls")
      .update(size_t(count) * sizeof(gpu::VplGpu), mWalkSlots.size() * sizeof(gpu::VplGpu), mWalkSlots.data());
}

namespace {
// The random stream of the emitters' first bounce (the spot lights' is bounce 1's).
constexpr int kEmitterBounceStream = 1000;
}  // namespace

// How many of the first bounce's VPLs come from the emitters (the rest from the spot lights' RSMs): in proportion
// to the power each kind of light emits (spot: ∫ I dω; emitters: π Σ L_e A), in luminance.
int VplSamplePass::emitterShareOfFirstBounce(const FrameContext& c, int firstBounce, bool spots, bool emitters) {
  if (!emitters) return 0;
  if (!spots) return firstBounce;
  if (mPowerScene != &c.scene) {
    mPowerScene = &c.scene;
    mEmitterPower = luminance(emittedFlux(collectEmitters(c.scene)));
  }
  double spotPower = 0.0;
  for (const SpotLight& l : c.scene.lights) spotPower += luminance(glm::dvec3(spotTotalPower(l)));
  const double total = spotPower + mEmitterPower;
  if (!(total > 0.0) || !std::isfinite(total)) return firstBounce / 2;
  const int n = int(std::lround(double(firstBounce) * mEmitterPower / total));
  // Both kinds keep at least one VPL when there are two to share.
  return firstBounce >= 2 ? std::clamp(n, 1, firstBounce - 1) : std::clamp(n, 0, firstBounce);
}

void VplSamplePass::execute(const FrameContext& c) {
  walkMedium(c);
  const int total = c.settings.getInt("vpl_sample.count");
  const int bounces = c.settings.getInt("vpl_sample.bounces");
  const uint32_t seed = uint32_t(c.settings.getInt("vpl_sample.seed"));
  const std::string bounceVisibility = c.settings.getEnum("vpl_sample.bounce_visibility");
  const std::vector<int> counts = manylight::vplCountsPerBounce(total, bounces);
  const bool spots = c.resources.has("rsm.flux");
  const int emitterVpls = emitterVplCount(c.scene, c.settings);
  const int emitterFirst = emitterVplFirst(c.settings);
  gl::Buffer& vpls = c.resources.getBuffer("vpl_sample.vpls");
  if (emitterVpls > 0) {
    vpls.copyFrom(c.resources.getBuffer("emitters.vpls"), 0, size_t(emitterFirst) * sizeof(gpu::VplGpu),
                  size_t(emitterVpls) * sizeof(gpu::VplGpu));
    gl::memoryBarrierAll();
  }
  // The first bounce: VPLs on what the spot lights see (their RSMs), then VPLs on what the emitter VPLs see
  // (further-bounce RSMs rendered from them), one contiguous range the next bounce draws its sources from.
  const int fromEmitters = emitterShareOfFirstBounce(c, counts[0], spots, emitterVpls > 0);
  const int fromSpots = counts[0] - fromEmitters;
  if (spots && fromSpots > 0) {
    const gl::Texture& flux = c.resources.get("rsm.flux");
    sampleFrom(c.resources.get("rsm.position"), c.resources.get("rsm.normal"), flux, flux.layers(), fromSpots, 0, 1,
               1, c);
  } else if (fromSpots > 0) {
    // Nothing to sample them from: leave them unused.
    const std::vector<gpu::VplGpu> unused(size_t(fromSpots), gpu::VplGpu{});
    vpls.update(0, unused.size() * sizeof(gpu::VplGpu), unused.data());
  }
  const std::string temporal = c.settings.getEnum("vpl_sample.temporal");
  // sharedSources: how many layers the previous bounce was shared among (LayerSampling::Shared), 0 if it was not.
  auto continuePaths = [&](int previousFirst, int previousCount, int sharedSources, int count, int first, int bounce,
                           int stream) {
    int sources = std::min({c.settings.getInt("vpl_sample.bounce_sources"), previousCount, mBounce.layers()});
    // A shared bounce's first VPL of each layer is a source (it stands for its layer's n_l VPLs).
    const bool fromShares = sharedSources > 0 && sharedSources <= sources;
    if (fromShares) sources = sharedSources;
    const float offset = manylight::bounceRandom(seed, stream).sourceOffset;
    if (bounceVisibility == "ism")
      splatBounceRsm(sources, previousFirst, previousCount, offset, fromShares, c);
    else if (bounceVisibility == "micro")
      microBounceRsm(sources, previousFirst, previousCount, offset, fromShares, c);
    else
      renderBounceRsm(sources, previousFirst, previousCount, offset, fromShares, c);
    gl::resetState();
    // coherent: shares in proportion to the sources' weights, each source's VPLs a prefix of one sequence, so a
    // moving light changes few shares and moves no VPL to another source (chosen by one CDF over the sources'
    // weights, a VPL near a boundary would jump across the room as the weights of all the sources before it
    // drift); stable: fixed shares.
    const bool strata = sources > 1 && count >= sources;
    const LayerSampling sampling = temporal == "stable"                ? LayerSampling::Fixed
                                   : temporal == "coherent" && strata ? LayerSampling::Shared
                                                                      : LayerSampling::ByWeight;
    sampleFrom(mBounce.position(), mBounce.normal(), mBounce.flux(), sources, count, first, bounce, stream, c,
               sampling);
    return sampling == LayerSampling::Shared ? sources : 0;
  };
  // The emitters' first bounce shares bounce 1's range with the spot lights' VPLs: the next bounce spreads its
  // sources over all of them.
  if (fromEmitters > 0) continuePaths(emitterFirst, emitterVpls, 0, fromEmitters, fromSpots, 1, kEmitterBounceStream);
  int first = 0, shared = 0;
  for (int b = 1; b < bounces; ++b) {
    const int previousFirst = first, previousCount = counts[size_t(b - 1)];
    first += previousCount;
    if (counts[size_t(b)] == 0) {
      shared = 0;
      continue;
    }
    shared = continuePaths(previousFirst, previousCount, shared, counts[size_t(b)], first, b + 1, b + 1);
  }
  const std::string tail = c.settings.getEnum("vpl_sample.tail");
  if (tail != "off") applyTail(counts, tail == "auto", c);
}

void VplSamplePass::applyTail(const std::vector<int>& counts, bool automatic, const FrameContext& c) {
  // The last bounce with VPLs, and the one before it (both must have some).
  int last = int(counts.size()) - 1;
  while (last >= 1 && counts[size_t(last)] == 0) --last;
  if (last < 1 || counts[size_t(last - 1)] == 0) return;
  // auto: only where the ratio is worth trusting. Imperfect bounce RSMs overcount each bounce's flux; and a last
  // bounce continued from fewer VPLs than vpl_sample.bounce_sources has a ratio as noisy as those few sources (and
  // few VPLs of its own, which the tail would turn into spikes).
  if (automatic && (c.settings.getEnum("vpl_sample.bounce_visibility") == "ism" ||
                    counts[size_t(last - 1)] < c.settings.getInt("vpl_sample.bounce_sources")))
    return;
  int first = 0;
  for (int b = 0; b < last - 1; ++b) first += counts[size_t(b)];
  c.resources.getBuffer("vpl_sample.vpls").bindStorage(ML_BINDING_VPLS);
  mTail.use();
  mTail.set("uPreviousFirst", first);
  mTail.set("uPreviousCount", counts[size_t(last - 1)]);
  mTail.set("uLastFirst", first + counts[size_t(last - 1)]);
  mTail.set("uLastCount", counts[size_t(last)]);
  mTail.set("uMaxRatio", float(c.settings.getFloat("vpl_sample.tail_max_ratio")));
  gl::dispatchCompute(1, 1, 1);
  gl::memoryBarrierAll();
}

}  // namespace ml
