// Animated scenes (README, "Animation"): a frame at time t equals the static scene with everything placed at its
// interpolated value, whatever frames came before it (no stale shadow map, VPL set or ISM point); and
// render.incremental changes which passes run, never a pixel.
#include <cstdio>
#include <map>
#include <sstream>

#include "GpuTestUtil.h"
#include "image/Metrics.h"
#include "passes/common/ManyLightMath.h"
#include "passes/ism/IsmPass.h"
#include "passes/vpl_sample/VplSamplePass.h"
#include "shared/Vpl.h"
#include "scene/ScenePose.h"

namespace ml::gputest {
namespace {

// The Cornell box of cornell_spot with its short box, its spot light and its camera animated; the box scales
// between its keys unless `rigid`.
std::string animatedScene(bool rigid = false) {
  std::string s = R"({
  "version": 1,
  "camera": {"position": [0, 1, 3.9], "target": [0, 1, 0], "up": [0, 1, 0], "fov_y_deg": 40,
             "animation": {"position": {"keys": [{"time": 0, "value": [0, 1, 3.9]}, {"time": 2, "value": [0.5, 1.3, 3.5]}]},
                           "fov_y_deg": {"keys": [{"time": 0, "value": 40}, {"time": 2, "value": 46}]}}},
  "materials": {"white": {"albedo": [0.725, 0.71, 0.68]}, "red": {"albedo": [0.63, 0.065, 0.05]},
                "green": {"albedo": [0.14, 0.45, 0.091]}},
  "objects": [
    {"type": "quad", "material": "white", "size": [2, 2], "transform": {"rotate_deg": [1, 0, 0, -90]}},
    {"type": "quad", "material": "white", "size": [2, 2], "transform": {"translate": [0, 2, 0], "rotate_deg": [1, 0, 0, 90]}},
    {"type": "quad", "material": "white", "size": [2, 2], "transform": {"translate": [0, 1, -1]}},
    {"type": "quad", "material": "red", "size": [2, 2], "transform": {"translate": [-1, 1, 0], "rotate_deg": [0, 1, 0, 90]}},
    {"type": "quad", "material": "green", "size": [2, 2], "transform": {"translate": [1, 1, 0], "rotate_deg": [0, 1, 0, -90]}},
    {"type": "box", "name": "short_box", "material": "white", "size": [0.6, 0.6, 0.6],
     "animation": {"transform": {"keys": [
       {"time": 0, "value": {"translate": [0.35, 0.3, 0.35], "rotate_deg": [0, 1, 0, -18]}},
       {"time": 1, "value": {"translate": [0.1, 0.45, 0.4], "rotate_deg": [1, 1, 0, 40], "scale": [1, 0.8, 1.2]}},
       {"time": 2, "value": {"translate": [0.3, 0.3, 0.2], "rotate_deg": [0, 1, 0, 120]}}]}}},
    {"type": "box", "material": "white", "size": [0.6, 1.2, 0.6],
     "transform": {"translate": [-0.35, 0.6, -0.35], "rotate_deg": [0, 1, 0, 18]}}
  ],
  "lights": [
    {"type": "spot", "position": [0.3, 1.95, 0], "target": [0, 0, 0], "intensity": [5, 5, 5],
     "cutoff_angle_deg": 35, "beam_width_deg": 25,
     "animation": {"position": {"keys": [{"time": 0, "value": [0.3, 1.95, 0]}, {"time": 1, "value": [0, 1.95, 0.3]},
                                         {"time": 2, "value": [-0.3, 1.95, 0]}], "loop": true},
                   "intensity": {"keys": [{"time": 0, "value": [5, 5, 5]}, {"time": 2, "value": [7, 5, 3]}]}}}
  ]
})";
  if (rigid) s.replace(s.find(R"(, "scale": [1, 0.8, 1.2])"), std::string(R"(, "scale": [1, 0.8, 1.2])").size(), "");
  return s;
}

// The scene as `posed` has it at a time, with every animation removed: a static scene whose objects, lights and
// camera stand where the animated ones were. Its formerly animated objects keep being drawn through their
// (now constant) transforms, so that it is placed bit for bit where the animated scene was (a scene written as JSON
// text would round the slerped rotation and flip a few shadow-edge pixels).
Scene staticCopy(const Scene& posed, const Camera& camera) {
  Scene s = posed;
  for (SceneObject& o : s.objects) o.animation.reset();
  for (Medium& m : s.media) m.animation.reset();
  for (LightAnimation& l : s.lightAnimations) l = LightAnimation{};
  s.cameraAnimation = CameraAnimation{};
  s.camera = s.baseCamera = camera;
  s.baseLights = s.lights;
  return s;
}

struct Placed {
  const char* name;
  std::vector<std::string> settings;
  // The imperfect shadow maps' points are drawn once, in proportion to the triangles' areas then, and follow the
  // geometry as (triangle, barycentrics): a box that scales keeps its first density, which a static scene drawn
  // at the scaled size does not have. Those cases move the box rigidly; even so the set drawn from the first
  // frame's areas and the set drawn from the placed copy's differ where rotated areas round differently, so a few
  // of the copy's points are elsewhere: ISM frames agree to 1e-5 (IsmFollowsGeometry checks the points exactly).
  bool rigid = false;
  double tolerance = 1e-6;
};

class AnimationGpu : public GpuTest, public ::testing::WithParamInterface<Placed> {};

TEST_P(AnimationGpu, FrameAtTimeEqualsTheStaticSceneWithEverythingPlaced) {
  const glm::ivec2 size(64, 64);
  const Scene animated = loadSceneText(animatedScene(GetParam().rigid));
  ASSERT_TRUE(animated.animated());
  std::vector<std::string> overrides = {"vpl_sample.count=256", "vpl_sample.bounces=2"};
  overrides.insert(overrides.end(), GetParam().settings.begin(), GetParam().settings.end());
  Renderer moving(animated, makeSettings(animated, size, overrides));
  // Frames before the one compared: each cache (shadow maps, RSMs, VPLs, ISM points, the box's transform) must
  // follow the scene, not keep an earlier time's.
  for (double t : {0.0, 0.4, 1.9}) moving.render(cameraAt(moving.scene(), t), 0, t);
  const double tolerance = GetParam().tolerance;
  for (double t : {0.7, 1.3}) {
    const Camera camera = cameraAt(moving.scene(), t);
    moving.render(camera, 0, t);
    const LayeredImage a = moving.readLayers({"combined", "direct", "indirect", "albedo"});
    const Scene placed = staticCopy(moving.scene(), camera);
    ASSERT_FALSE(placed.animated());
    // Placed where the analytic values say (a check of the posing against the tracks themselves).
    EXPECT_EQ(placed.lights[0].position, lightAt(animated, 0, t).position);
    EXPECT_EQ(placed.objects[5].current, objectTransformAt(animated.objects[5], t).matrix());
    Renderer still(placed, makeSettings(placed, size, overrides));
    const LayeredImage b = renderLayers(still, placed.camera, {"combined", "direct", "indirect", "albedo"});
    for (const char* name : {"combined", "direct", "indirect", "albedo"}) {
      const double e = relMse(layer(a, name), layer(b, name));
      EXPECT_LE(e, tolerance) << GetParam().name << " t=" << t << " layer " << name;
      ASSERT_TRUE(std::isfinite(e));
    }
  }
  // The frames compared differ from the first one (the scene did move).
  moving.render(cameraAt(moving.scene(), 0.0), 0, 0.0);
  const LayeredImage first = moving.readLayers({"combined"});
  moving.render(cameraAt(moving.scene(), 0.7), 0, 0.7);
  EXPECT_GT(relMse(layer(moving.readLayers({"combined"}), "combined"), layer(first, "combined")), 1e-3);
}

INSTANTIATE_TEST_SUITE_P(Visibility, AnimationGpu,
                         ::testing::Values(Placed{"exact", {}}, Placed{"exact_incremental", {"render.incremental=true"}},
                                           Placed{"ism", {"vpl_gather.visibility=ism"}, true, 1e-5},
                                           Placed{"ism_incremental", {"vpl_gather.visibility=ism", "render.incremental=true"}, true, 1e-5},
                                           Placed{"ism_bounces", {"vpl_gather.visibility=ism", "vpl_sample.bounce_visibility=ism"}, true, 1e-5},
                                           Placed{"micro", {"vpl_gather.visibility=micro"}},
                                           // The hierarchy built at the first frame and refitted cuts a little
                                           // differently from one built at the placed positions, so the bounce RSMs'
                                           // texels (and VPLs) differ slightly: up to 7.7e-5 measured, and
                                           // 1.7e-4 to 6.6e-4 when the refit is left out.
                                           Placed{"micro_bounces", {"vpl_sample.bounce_visibility=micro"}, false, 1.2e-4}),
                         [](const auto& p) { return std::string(p.param.name); });

// The imperfect shadow maps' points follow a moving object: the same (triangle, barycentrics) set as on the first
// frame, at the triangles' new places (the GPU buffer the splat reads, against the posed triangles on the CPU).
class IsmFollowsGeometry : public GpuTest {};

TEST_F(IsmFollowsGeometry, PointsAreTheFirstFramesSetAtTheMovedTriangles) {
  const Scene animated = loadSceneText(animatedScene());
  Renderer r(animated, makeSettings(animated, {32, 32}, {"vpl_sample.count=64", "vpl_gather.visibility=ism"}));
  r.render(cameraAt(r.scene(), 0.0), 0, 0.0);
  const auto* ism = dynamic_cast<const IsmPass*>(r.findPass("ism"));
  ASSERT_NE(ism, nullptr);
  const std::vector<SurfacePoint> first = ism->pointSet().points();
  for (double t : {0.6, 1.4}) {
    r.render(cameraAt(r.scene(), t), 0, t);
    ASSERT_EQ(ism->pointSet().points().size(), first.size());
    const TriangleSoup soup = TriangleSoup::fromScene(r.scene());
    const std::vector<glm::vec4> want = ism->pointSet().worldPositions(soup);
    std::vector<glm::vec4> have(want.size());
    ism->points().read(0, have.size() * sizeof(glm::vec4), have.data());
    size_t same = 0, moved = 0;
    const std::vector<glm::vec4> atStart = ism->pointSet().worldPositions(TriangleSoup::fromScene(animated));
    for (size_t i = 0; i < want.size(); ++i) {
      same += have[i] == want[i];
      moved += glm::length(glm::vec3(have[i] - atStart[i])) > 1e-3f;
      EXPECT_EQ(ism->pointSet().points()[i].triangle, first[i].triangle);
    }
    EXPECT_EQ(same, want.size()) << "t=" << t;
    EXPECT_GT(moved, 0u) << "no point moved at t=" << t;  // the box's points did
  }
}

// One kind of motion at a time: which passes a frame reruns under render.incremental, and that its image is bit
// for bit the one every pass rerun gives.
struct Motion {
  const char* name;
  const char* animation;  // the JSON spliced into the scene
  std::vector<std::string> mustRun, mustSkip;
};

class IncrementalGpu : public GpuTest, public ::testing::WithParamInterface<Motion> {};

TEST_P(IncrementalGpu, RerunsOnlyWhatTheMotionChangesAndGivesTheSameImage) {
  const Motion& m = GetParam();
  nlohmann::json j = nlohmann::json::parse(animatedScene());
  j["camera"].erase("animation");
  j["lights"][0].erase("animation");
  j["objects"][5].erase("animation");
  j["objects"][5]["transform"] = {{"translate", {0.35, 0.3, 0.35}}, {"rotate_deg", {0, 1, 0, -18}}};
  const nlohmann::json anim = nlohmann::json::parse(m.animation);
  if (anim.contains("camera")) j["camera"]["animation"] = anim["camera"];
  if (anim.contains("light")) j["lights"][0]["animation"] = anim["light"];
  if (anim.contains("object")) {
    j["objects"][5].erase("transform");
    j["objects"][5]["animation"] = anim["object"];
  }
  const Scene scene = loadSceneText(j.dump());
  const glm::ivec2 size(48, 48);
  const std::vector<std::string> base = {"vpl_sample.count=128", "vpl_sample.bounces=2", "vpl_gather.visibility=ism"};
  std::vector<std::string> inc = base;
  inc.push_back("render.incremental=true");
  Renderer incremental(scene, makeSettings(scene, size, inc));
  Renderer full(scene, makeSettings(scene, size, base));
  for (int f = 0; f < 3; ++f) {
    const double t = 0.5 * f;
    incremental.render(cameraAt(incremental.scene(), t), unsigned(f), t);
    full.render(cameraAt(full.scene(), t), unsigned(f), t);
    const LayeredImage a = incremental.readLayers({"combined", "indirect"});
    const LayeredImage b = full.readLayers({"combined", "indirect"});
    EXPECT_EQ(layer(a, "combined").data, layer(b, "combined").data) << m.name << " frame " << f;
    EXPECT_EQ(layer(a, "indirect").data, layer(b, "indirect").data) << m.name << " frame " << f;
    if (f == 0) continue;
    const std::vector<std::string>& ran = incremental.lastPassesRun();
    auto has = [&](const std::string& p) { return std::find(ran.begin(), ran.end(), p) != ran.end(); };
    for (const std::string& p : m.mustRun) EXPECT_TRUE(has(p)) << m.name << ": " << p << " did not run";
    for (const std::string& p : m.mustSkip) EXPECT_FALSE(has(p)) << m.name << ": " << p << " ran";
    EXPECT_EQ(full.lastPassesRun(), full.passNames());
  }
}

INSTANTIATE_TEST_SUITE_P(
    Motions, IncrementalGpu,
    ::testing::Values(
        Motion{"camera",
               R"({"camera": {"position": {"keys": [{"time": 0, "value": [0, 1, 3.9]}, {"time": 1, "value": [0.4, 1.2, 3.4]}]}}})",
               {"gbuffer", "direct", "vpl_gather", "composite"},
               {"light_shadow", "rsm", "vpl_sample", "ism"}},
        Motion{"light",
               R"({"light": {"position": {"keys": [{"time": 0, "value": [0.3, 1.95, 0]}, {"time": 1, "value": [0, 1.95, 0.3]}]}}})",
               {"light_shadow", "rsm", "vpl_sample", "ism", "vpl_gather"},
               {}},
        Motion{"object",
               R"({"object": {"transform": {"keys": [{"time": 0, "value": {"translate": [0.35, 0.3, 0.35]}}, {"time": 1, "value": {"translate": [0.1, 0.3, 0.5]}}]}}})",
               {"light_shadow", "rsm", "vpl_sample", "ism", "gbuffer"},
               {}},
        Motion{"nothing", R"({})", {"gbuffer", "composite"}, {"light_shadow", "rsm", "vpl_sample", "ism"}}),
    [](const auto& p) { return std::string(p.param.name); });

// vpl_sample.temporal: coherent keeps the VPL set of a still scene from frame to frame; random draws a new one.
class TemporalGpu : public GpuTest {};

TEST_F(TemporalGpu, RandomDrawsNewVplsEachFrameCoherentKeepsThem) {
  const Scene scene = loadSceneFile(shippedScene("cornell_spot.json"));
  const glm::ivec2 size(32, 32);
  for (const char* mode : {"coherent", "random"}) {
    Renderer r(scene, makeSettings(scene, size, {"vpl_sample.count=64", std::string("vpl_sample.temporal=") + mode}));
    r.render(scene.camera, 0, 0.0);
    const std::vector<float> a = layer(r.readLayers({"indirect"}), "indirect").data;
    r.render(scene.camera, 1, 0.0);
    const std::vector<float> b = layer(r.readLayers({"indirect"}), "indirect").data;
    if (std::string(mode) == "coherent")
      EXPECT_EQ(a, b);
    else
      EXPECT_NE(a, b);
  }
}

}  // namespace
}  // namespace ml::gputest

namespace ml::gputest {
namespace {

// vpl_sample.temporal = stable: bounce 2's VPL i comes from the source layerStratum(i) names (flux.w encodes the
// texel: (layer · size + y) · size + x), and each source's VPLs carry its whole weight. coherent: the first VPL of each
// lit source at the front (VPL l from source l), the source's count its layerShares of the weights (each source's
// VPLs carry its weight W_l, so summing their mean flux per source recovers W_l). Either way the bounce's total weight
// is the same: the same light, differently shared.
class StableVplsGpu : public GpuTest {};

TEST_F(StableVplsGpu, EachSourceKeepsItsShareAndTheBounceItsLight) {
  const Scene scene = loadSceneFile(shippedScene("cornell_spot.json"));
  const int count = 512;  // 256 in bounce 1, 256 in bounce 2 (vplCountsPerBounce), from 64 sources
  std::map<std::string, glm::dvec3> totals;
  for (const char* mode : {"coherent", "stable"}) {
    Renderer r(scene, makeSettings(scene, {32, 32}, {"vpl_sample.count=" + std::to_string(count), "vpl_sample.bounces=2",
                                                      std::string("vpl_sample.temporal=") + mode}));
    r.render(scene.camera, 0, 0.0);
    const std::vector<int> perBounce = manylight::vplCountsPerBounce(count, 2);
    std::vector<gpu::VplGpu> vpls(static_cast<size_t>(count));
    r.resources().getBuffer("vpl_sample.vpls").read(0, vpls.size() * sizeof(gpu::VplGpu), vpls.data());
    const int sources = std::min(r.settings().getInt("vpl_sample.bounce_sources"), perBounce[0]);
    const int size = r.settings().getInt("vpl_sample.bounce_resolution");
    glm::dvec3 total(0.0);
    int matching = 0, lit = 0, frontMatching = 0, frontLit = 0;
    std::vector<double> weight(size_t(sources), 0.0);
    std::vector<int> counted(size_t(sources), 0);
    for (int i = 0; i < perBounce[1]; ++i) {
      const gpu::VplGpu& v = vpls[size_t(perBounce[0] + i)];
      if (!(v.flux.x + v.flux.y + v.flux.z > 0.0f)) continue;
      ++lit;
      EXPECT_EQ(v.positionBounce.w, 2.0f);
      total += glm::dvec3(v.flux);
      const int layer = int(v.flux.w) / (size * size);
      matching += layer == manylight::layerStratum(i, perBounce[1], sources).layer;
      ASSERT_LT(layer, sources);
      weight[size_t(layer)] += (double(v.flux.x) + double(v.flux.y) + double(v.flux.z)) / 3.0;
      ++counted[size_t(layer)];
      if (i < sources) {
        ++frontLit;
        frontMatching += layer == i;
      }
    }
    totals[mode] = total;
    ASSERT_GT(lit, perBounce[1] * 9 / 10) << mode;
    if (std::string(mode) == "stable") {
      EXPECT_EQ(matching, lit) << "a stable VPL left its source's stratum";
    } else {
      EXPECT_LT(matching, lit) << "coherent shares by weight, not in equal strata";
      EXPECT_EQ(frontMatching, frontLit) << "coherent's VPL l is not source l's first";
      // The shares from the recovered weights: the same counts (a float tie may move one VPL between two sources).
      const std::vector<float> w(weight.begin(), weight.end());
      const manylight::LayerShares shares = manylight::layerShares(w, perBounce[1]);
      int differ = 0;
      for (int l = 0; l < sources; ++l) differ += shares.count[size_t(l)] != counted[size_t(l)] ? 1 : 0;
      EXPECT_LE(differ, 2) << "coherent's counts per source are not its layerShares";
    }
  }
  // Exact for the mean of the channels (the weight); each channel alone is an estimate.
  const double stable = (totals["stable"].x + totals["stable"].y + totals["stable"].z) / 3.0;
  const double coherent = (totals["coherent"].x + totals["coherent"].y + totals["coherent"].z) / 3.0;
  EXPECT_NEAR(stable, coherent, 1e-4 * coherent);
}

// coherent, an open scene (a wide box on a floor, lit from above: the VPLs on its top see nothing above them):
// sources that see nothing give their layer no VPLs, and the next
// bounce's source table (sample.comp, CPU twin sharedSources) splits the layers with the most VPLs per source into
// those empty sources, so the next bounce keeps all its sources. The table the GPU wrote equals the CPU's for the
// counts per source the VPLs show, every lit layer's sources stand for its n_l VPLs together, and each source VPL
// belongs to its layer.
TEST_F(StableVplsGpu, UnlitSourcesAreRefilledFromTheFullestOnes) {
  const Scene scene = loadSceneText(R"({
    "version": 1,
    "camera": {"position": [0, 2.5, 4], "target": [0, 0.2, 0], "up": [0, 1, 0], "fov_y_deg": 40},
    "materials": {"white": {"albedo": [0.7, 0.7, 0.7]}},
    "objects": [
      {"type": "quad", "name": "floor", "material": "white", "size": [6, 6],
       "transform": {"rotate_deg": [1, 0, 0, -90]}},
      {"type": "box", "name": "table", "material": "white", "size": [1.6, 0.4, 1.6],
       "transform": {"translate": [0, 0.2, 0]}}
    ],
    "lights": [{"type": "spot", "name": "key", "position": [0, 3, 0], "direction": [0, -1, 0],
                "intensity": [20, 20, 20], "cutoff_angle_deg": 35, "beam_width_deg": 30}]
  })");
  const int count = 512;
  Renderer r(scene, makeSettings(scene, {32, 32}, {"vpl_sample.count=" + std::to_string(count), "vpl_sample.bounces=2"}));
  r.render(scene.camera, 0, 0.0);
  const std::vector<int> perBounce = manylight::vplCountsPerBounce(count, 2);
  const int sources = std::min(r.settings().getInt("vpl_sample.bounce_sources"), perBounce[0]);
  const int size = r.settings().getInt("vpl_sample.bounce_resolution");
  std::vector<gpu::VplGpu> vpls(static_cast<size_t>(count));
  r.resources().getBuffer("vpl_sample.vpls").read(0, vpls.size() * sizeof(gpu::VplGpu), vpls.data());
  std::vector<double> weight(size_t(sources), 0.0);
  std::vector<int> counted(size_t(sources), 0);
  for (int i = 0; i < perBounce[1]; ++i) {
    const gpu::VplGpu& v = vpls[size_t(perBounce[0] + i)];
    if (!(v.flux.x + v.flux.y + v.flux.z > 0.0f)) continue;
    const int layer = int(v.flux.w) / (size * size);
    ASSERT_LT(layer, sources);
    weight[size_t(layer)] += (double(v.flux.x) + double(v.flux.y) + double(v.flux.z)) / 3.0;
    ++counted[size_t(layer)];
  }
  // The GPU's shares as its VPLs show them (the layout of sharedStratum), and the CPU's table for them.
  manylight::LayerShares shares;
  shares.count = counted;
  shares.extraFirst.assign(size_t(sources), 0);
  int next = 0, unlit = 0;
  for (int l = 0; l < sources; ++l) {
    shares.extraFirst[size_t(l)] = next;
    next += std::max(counted[size_t(l)] - 1, 0);
    unlit += counted[size_t(l)] == 0 ? 1 : 0;
  }
  std::printf("box on a floor, bounce 2: %d of %d sources see nothing\n", unlit, sources);
  ASSERT_GT(unlit, 0) << "the scene no longer exercises empty sources";
  const std::vector<manylight::SharedSource> expected = manylight::sharedSources(shares);
  const auto* pass = dynamic_cast<const VplSamplePass*>(r.findPass("vpl_sample"));
  ASSERT_NE(pass, nullptr);
  std::vector<manylight::SharedSource> table(static_cast<size_t>(sources));
  pass->sharedSourceTable().read(0, table.size() * sizeof(manylight::SharedSource), table.data());
  std::vector<double> standsFor(size_t(sources), 0.0);
  int refilled = 0;
  for (int s = 0; s < sources; ++s) {
    EXPECT_EQ(table[size_t(s)].slot, expected[size_t(s)].slot) << "source " << s;
    EXPECT_FLOAT_EQ(table[size_t(s)].scale, expected[size_t(s)].scale) << "source " << s;
    if (!(table[size_t(s)].scale > 0.0f)) continue;
    const int layer = int(vpls[size_t(perBounce[0] + table[size_t(s)].slot)].flux.w) / (size * size);
    standsFor[size_t(layer)] += double(table[size_t(s)].scale);
    refilled += counted[size_t(s)] == 0 ? 1 : 0;
  }
  for (int l = 0; l < sources; ++l) EXPECT_NEAR(standsFor[size_t(l)], double(counted[size_t(l)]), 1e-4) << "layer " << l;
  EXPECT_EQ(refilled, unlit) << "an empty source was not refilled (there are VPLs to split)";
}

}  // namespace
}  // namespace ml::gputest
