// Capture scripts: parsing of a full script, per-frame defaults and overrides, sweep expansion (cross product,
// output stems, order) and every error path with its JSON pointer.
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <random>
#include <set>
#include <string>

#include "CaptureScript.h"
#include "core/Error.h"
#include "render/BuiltinProperties.h"
#include "render/Renderer.h"
#include "TestSupport.h"

namespace ml::app {
namespace {

namespace fs = std::filesystem;
using nlohmann::json;

// A scratch folder holding a placeholder scene (only its existence is checked when parsing a capture).
class CaptureDir : public ml::test::TempDir {
 public:
  CaptureDir() { write("scene.json", "{}\n"); }
  fs::path writeJson(const std::string& rel, const json& j) const { return write(rel, j.dump(2)); }
};


// A minimal valid script around `frames` (and optionally more top-level keys).
json script(json frames, json extra = json::object()) {
  json j = {{"scene", "scene.json"}, {"frames", std::move(frames)}};
  for (auto it = extra.begin(); it != extra.end(); ++it) j[it.key()] = it.value();
  return j;
}

CaptureScript load(const fs::path& file) { return loadCaptureScript(file, builtinProperties()); }

InputError expectLoadError(const CaptureDir& dir, const json& j) {
  const fs::path file = dir.writeJson("capture.json", j);
  try {
    load(file);
  } catch (const InputError& e) {
    EXPECT_EQ(e.file(), file.string());
    return e;
  } catch (const std::exception& e) {
    ADD_FAILURE() << "expected InputError, got: " << e.what();
    return InputError("", "", "");
  }
  ADD_FAILURE() << "expected InputError for " << j.dump();
  return InputError("", "", "");
}

TEST(CaptureScript, FullScriptWithSceneRelativeToCaptureFile) {
  CaptureDir dir;
  const fs::path cornell = fs::path(ML_SOURCE_DIR) / "scenes" / "cornell_spot.json";
  ASSERT_TRUE(fs::exists(cornell));
  const fs::path captureDir = dir.path() / "captures" / "deep";
  fs::create_directories(captureDir);
  const std::string rel = fs::relative(cornell, captureDir).generic_string();
  const json j = json::parse(R"({
    "version": 1,
    "settings": {"render.size": [64, 32], "direct": {"pcf_radius": 2}},
    "time_step": 0.5,
    "timing": {"warmup": 2, "frames": 3},
    "outputs": ["exr", "stats"],
    "layers": ["combined", "depth"],
    "frames": [
      {"name": "front", "camera": {"position": [0, 1, 4], "target": [0, 1, 0], "up": [0, 1, 0], "fov_y_deg": 30}},
      {"name": "side", "time": 2.25, "settings": {"tonemap.view": "ACES SDR"}, "outputs": ["png"],
       "layers": ["normal"]},
      {}
    ]
  })");
  json withScene = j;
  withScene["scene"] = rel;
  const fs::path file = dir.writeJson("captures/deep/capture.json", withScene);
  const CaptureScript s = load(file);

  EXPECT_EQ(s.file, file);
  EXPECT_TRUE(fs::equivalent(s.scene, cornell)) << s.scene;
  EXPECT_EQ(s.settings, j.at("settings"));
  EXPECT_DOUBLE_EQ(s.timeStep, 0.5);
  EXPECT_EQ(s.warmupFrames, 2);
  EXPECT_EQ(s.timedFrames, 3);
  ASSERT_EQ(s.frames.size(), 3u);

  const CaptureFrame& front = s.frames[0];
  EXPECT_EQ(front.name, "front");
  ASSERT_TRUE(front.camera.position && front.camera.target && front.camera.up && front.camera.fovYDeg);
  EXPECT_EQ(*front.camera.position, glm::vec3(0, 1, 4));
  EXPECT_FLOAT_EQ(*front.camera.fovYDeg, 30.0f);
  EXPECT_FALSE(front.time.has_value());
  EXPECT_EQ(front.outputs, (std::vector<std::string>{"exr", "stats"}));  // script defaults
  EXPECT_EQ(front.layers, (std::vector<std::string>{"combined", "depth"}));
  EXPECT_TRUE(front.settings.empty());

  const CaptureFrame& side = s.frames[1];
  ASSERT_TRUE(side.time.has_value());
  EXPECT_DOUBLE_EQ(*side.time, 2.25);
  EXPECT_EQ(side.settings, json::parse(R"({"tonemap.view": "ACES SDR"})"));
  EXPECT_EQ(side.settingsPath, "/frames/1/settings");
  EXPECT_EQ(side.outputs, (std::vector<std::string>{"png"}));
  EXPECT_EQ(side.layers, (std::vector<std::string>{"normal"}));
  EXPECT_FALSE(side.camera.position.has_value());

  EXPECT_EQ(s.frames[2].name, "frame2");  // default name: frame<index>
  EXPECT_FALSE(s.frames[2].time.has_value());

  // Without a sweep every frame is one job, stem = frame name, in frame order.
  const auto jobs = expandCapture(s);
  ASSERT_EQ(jobs.size(), 3u);
  for (size_t i = 0; i < jobs.size(); ++i) {
    EXPECT_EQ(jobs[i].frameIndex, i);
    EXPECT_EQ(jobs[i].frame, &s.frames[i]);
    EXPECT_EQ(jobs[i].outputStem, s.frames[i].name);
    EXPECT_TRUE(jobs[i].sweepValues.empty());
    // The capture command renders a frame without "time" at frame index * time_step.
    const double t = jobs[i].frame->time.value_or(double(jobs[i].frameIndex) * s.timeStep);
    EXPECT_DOUBLE_EQ(t, i == 1 ? 2.25 : 0.5 * double(i));
  }
}

TEST(CaptureScript, Defaults) {
  CaptureDir dir;
  const CaptureScript s = load(dir.writeJson("capture.json", script(json::array({json::object()}))));
  EXPECT_EQ(s.scene, dir.path() / "scene.json");
  EXPECT_DOUBLE_EQ(s.timeStep, 1.0 / 60.0);
  EXPECT_EQ(s.warmupFrames, 0);
  EXPECT_EQ(s.timedFrames, 1);
  EXPECT_TRUE(s.settings.empty());
  EXPECT_TRUE(s.sweep.empty());
  ASSERT_EQ(s.frames.size(), 1u);
  EXPECT_EQ(s.frames[0].name, "frame0");
  EXPECT_EQ(s.frames[0].outputs, (std::vector<std::string>{"exr", "png"}));
  EXPECT_TRUE(s.frames[0].layers.empty());  // empty: all layers
}

TEST(CaptureScript, CameraOverrideAppliesOnlySetFields) {
  Camera c;
  c.position = {1, 2, 3};
  c.target = {0, 0, 0};
  c.up = {0, 1, 0};
  c.fovYDeg = 45.0f;
  CameraOverride o;
  o.target = glm::vec3(0, 0, -1);
  o.fovYDeg = 20.0f;
  const Camera r = o.applyTo(c);
  EXPECT_EQ(r.position, glm::vec3(1, 2, 3));
  EXPECT_EQ(r.target, glm::vec3(0, 0, -1));
  EXPECT_EQ(r.up, glm::vec3(0, 1, 0));
  EXPECT_FLOAT_EQ(r.fovYDeg, 20.0f);
}

TEST(CaptureScript, SweepCrossProductStemsAndOrder) {
  CaptureDir dir;
  const json j = script(json::parse(R"([{"name": "a"}, {"name": "b"}])"),
                        json::parse(R"({"sweep": {"light_shadow.resolution": [256, 512, 1024],
                                                  "direct.pcf_radius": [1, 2]}})"));
  const CaptureScript s = load(dir.writeJson("capture.json", j));
  ASSERT_EQ(s.sweep.size(), 2u);
  // Axes in key order.
  EXPECT_EQ(s.sweep[0].key, "direct.pcf_radius");
  EXPECT_EQ(s.sweep[1].key, "light_shadow.resolution");
  const auto jobs = expandCapture(s);
  ASSERT_EQ(jobs.size(), 2u * 2u * 3u);
  std::set<std::string> stems;
  for (const auto& job : jobs) {
    EXPECT_TRUE(stems.insert(job.outputStem).second) << "duplicate stem " << job.outputStem;
    ASSERT_EQ(job.sweepValues.size(), 2u);
  }
  EXPECT_EQ(jobs[0].outputStem, "a__direct.pcf_radius=1__light_shadow.resolution=256");
  EXPECT_EQ(jobs[1].outputStem, "a__direct.pcf_radius=2__light_shadow.resolution=256");
  EXPECT_EQ(jobs[2].outputStem, "a__direct.pcf_radius=1__light_shadow.resolution=512");
  EXPECT_EQ(jobs[5].outputStem, "a__direct.pcf_radius=2__light_shadow.resolution=1024");
  EXPECT_EQ(jobs[6].outputStem, "b__direct.pcf_radius=1__light_shadow.resolution=256");
  EXPECT_EQ(jobs[11].outputStem, "b__direct.pcf_radius=2__light_shadow.resolution=1024");
  for (size_t i = 0; i < 6; ++i) EXPECT_EQ(jobs[i].frameIndex, 0u);
  for (size_t i = 6; i < 12; ++i) EXPECT_EQ(jobs[i].frameIndex, 1u);
  EXPECT_EQ(jobs[3].sweepValues[0], (std::pair<std::string, json>{"direct.pcf_radius", 2}));
  EXPECT_EQ(jobs[3].sweepValues[1], (std::pair<std::string, json>{"light_shadow.resolution", 512}));
  // Deterministic: expanding again gives the same jobs.
  const auto again = expandCapture(s);
  ASSERT_EQ(again.size(), jobs.size());
  for (size_t i = 0; i < jobs.size(); ++i) EXPECT_EQ(again[i].outputStem, jobs[i].outputStem);
}

TEST(CaptureScript, SweepValueTags) {
  CaptureDir dir;
  const json j = script(json::parse(R"([{"name": "f"}])"),
                        json::parse(R"({"sweep": {"render.size": [[64, 32]], "tonemap.view": ["ACES SDR"],
                                                  "direct.shadows": [false], "direct.shadow_bias": [0.25]}})"));
  const auto jobs = expandCapture(load(dir.writeJson("capture.json", j)));
  ASSERT_EQ(jobs.size(), 1u);
  EXPECT_EQ(jobs[0].outputStem,
            "f__direct.shadow_bias=0.25__direct.shadows=false__render.size=64x32__tonemap.view=ACES_SDR");
}

TEST(CaptureScript, SequenceFramesAtEachTimeStepNumbered) {
  CaptureDir dir;
  const json j = {{"scene", "scene.json"}, {"outputs", {"exr"}},
                  {"sequence", {{"from", 0.5}, {"to", 1.5}, {"fps", 4}, {"name", "orbit"}}}};
  const CaptureScript s = load(dir.writeJson("capture.json", j));
  ASSERT_TRUE(s.sequence);
  ASSERT_EQ(s.frames.size(), 4u);  // 0.5, 0.75, 1.0, 1.25: "to" itself is not a frame
  EXPECT_EQ(s.frames[0].name, "orbit_0000");
  EXPECT_EQ(s.frames[3].name, "orbit_0003");
  EXPECT_DOUBLE_EQ(*s.frames[3].time, 1.25);
  // The MP4 is made from PNGs: png joins the outputs.
  EXPECT_NE(std::find(s.frames[0].outputs.begin(), s.frames[0].outputs.end(), "png"), s.frames[0].outputs.end());
  const json noVideo = {{"scene", "scene.json"}, {"outputs", {"exr"}},
                        {"sequence", {{"from", 0}, {"to", 1}, {"fps", 2}, {"mp4", false}}}};
  const CaptureScript n = load(dir.writeJson("capture2.json", noVideo));
  EXPECT_EQ(n.frames[0].outputs, std::vector<std::string>{"exr"});
  EXPECT_EQ(n.frames[1].name, "frame_0001");
}

TEST(CaptureScriptErrors, BadSequences) {
  CaptureDir dir;
  InputError e = expectLoadError(dir, script(json::array({json::object()}),
                                             {{"sequence", {{"from", 0}, {"to", 1}, {"fps", 2}}}}));
  EXPECT_EQ(e.jsonPath(), "/frames");
  EXPECT_HAS(e.message(), "not both");
  const auto seq = [](json body) { return json{{"scene", "scene.json"}, {"sequence", std::move(body)}}; };
  e = expectLoadError(dir, seq({{"from", 1}, {"to", 1}, {"fps", 2}}));
  EXPECT_EQ(e.jsonPath(), "/sequence/to");
  e = expectLoadError(dir, seq({{"from", 0}, {"to", 1}, {"fps", 0}}));
  EXPECT_EQ(e.jsonPath(), "/sequence/fps");
  e = expectLoadError(dir, seq({{"from", 0}, {"to", 1}, {"fps", 2}, {"speed", 1}}));
  EXPECT_EQ(e.jsonPath(), "/sequence/speed");
  e = expectLoadError(dir, seq({{"from", 0}, {"to", 1}, {"fps", 2}, {"name", "a/b"}}));
  EXPECT_EQ(e.jsonPath(), "/sequence/name");
  e = expectLoadError(dir, seq({{"from", 0}, {"to", 1e6}, {"fps", 1000}}));
  EXPECT_EQ(e.jsonPath(), "/sequence");
}

TEST(CaptureScriptErrors, UnknownTopLevelKey) {
  CaptureDir dir;
  const InputError e = expectLoadError(dir, script(json::array({json::object()}), {{"frame", 1}}));
  EXPECT_EQ(e.jsonPath(), "/frame");
  EXPECT_HAS(e.message(), "unknown key");
}

TEST(CaptureScriptErrors, UnknownFrameAndCameraKeys) {
  CaptureDir dir;
  InputError e = expectLoadError(dir, script(json::parse(R"([{}, {"nmae": "x"}])")));
  EXPECT_EQ(e.jsonPath(), "/frames/1/nmae");
  e = expectLoadError(dir, script(json::parse(R"([{"camera": {"fov": 3}}])")));
  EXPECT_EQ(e.jsonPath(), "/frames/0/camera/fov");
  e = expectLoadError(dir, script(json::parse(R"([{"camera": {"position": [1, 2]}}])")));
  EXPECT_EQ(e.jsonPath(), "/frames/0/camera/position");
  EXPECT_EQ(e.message(), "expected 3 numbers");
  e = expectLoadError(dir, script(json::array({json::object()}), {{"timing", {{"warmup", 1}, {"count", 2}}}}));
  EXPECT_EQ(e.jsonPath(), "/timing/count");
  e = expectLoadError(dir, script(json::array({json::object()}), {{"version", 2}}));
  EXPECT_EQ(e.jsonPath(), "/version");
  EXPECT_HAS(e.message(), "unsupported capture version");
}

TEST(CaptureScriptErrors, MissingSceneFile) {
  CaptureDir dir;
  json j = script(json::array({json::object()}));
  j["scene"] = "nowhere/missing.json";
  const InputError e = expectLoadError(dir, j);
  EXPECT_EQ(e.jsonPath(), "/scene");
  EXPECT_HAS(e.message(), "scene file not found");
  EXPECT_HAS(e.message(), "missing.json");
  j.erase("scene");
  const InputError e2 = expectLoadError(dir, j);
  EXPECT_EQ(e2.jsonPath(), "/");
  EXPECT_HAS(e2.message(), "missing required key \"scene\"");
}

TEST(CaptureScriptErrors, UnknownOutputKind) {
  CaptureDir dir;
  InputError e = expectLoadError(dir, script(json::array({json::object()}), {{"outputs", {"exr", "jpg"}}}));
  EXPECT_EQ(e.jsonPath(), "/outputs/1");
  EXPECT_HAS(e.message(), "unknown output \"jpg\"");
  EXPECT_HAS(e.message(), "exr, png, stats");
  e = expectLoadError(dir, script(json::parse(R"([{}, {"outputs": ["tiff"]}])")));
  EXPECT_EQ(e.jsonPath(), "/frames/1/outputs/0");
  e = expectLoadError(dir, script(json::parse(R"([{"outputs": "png"}])")));
  EXPECT_EQ(e.jsonPath(), "/frames/0/outputs");
}

TEST(CaptureScriptErrors, UnknownLayer) {
  CaptureDir dir;
  InputError e = expectLoadError(dir, script(json::array({json::object()}), {{"layers", {"combined", "shadow"}}}));
  EXPECT_EQ(e.jsonPath(), "/layers/1");
  EXPECT_HAS(e.message(), "unknown layer \"shadow\"");
  for (const auto& n : Renderer::layerNames()) EXPECT_HAS(e.message(), n);
  e = expectLoadError(dir, script(json::parse(R"([{"layers": ["depth", "Depth"]}])")));
  EXPECT_EQ(e.jsonPath(), "/frames/0/layers/1");
}

TEST(CaptureScriptErrors, DuplicateFrameName) {
  CaptureDir dir;
  InputError e = expectLoadError(dir, script(json::parse(R"([{"name": "x"}, {"name": "y"}, {"name": "x"}])")));
  EXPECT_EQ(e.jsonPath(), "/frames/2/name");
  EXPECT_HAS(e.message(), "duplicate frame name \"x\"");
  // A default name that collides with an explicit one blames the unnamed frame.
  e = expectLoadError(dir, script(json::parse(R"([{"name": "frame1"}, {}])")));
  EXPECT_EQ(e.jsonPath(), "/frames/1");
  EXPECT_HAS(e.message(), "duplicate frame name \"frame1\"");
  e = expectLoadError(dir, script(json::parse(R"([{"name": "a/b"}])")));
  EXPECT_EQ(e.jsonPath(), "/frames/0/name");
  EXPECT_HAS(e.message(), "plain file name");
  e = expectLoadError(dir, script(json::parse(R"([{"name": ""}])")));
  EXPECT_EQ(e.jsonPath(), "/frames/0/name");
}

TEST(CaptureScriptErrors, BadSettings) {
  CaptureDir dir;
  InputError e =
      expectLoadError(dir, script(json::array({json::object()}), {{"settings", {{"direct.pcf_radius", 1.5}}}}));
  EXPECT_EQ(e.jsonPath(), "/settings/direct.pcf_radius");
  e = expectLoadError(dir, script(json::parse(R"([{}, {"settings": {"direct": {"nope": 1}}}])")));
  EXPECT_EQ(e.jsonPath(), "/frames/1/settings/direct/nope");
  EXPECT_HAS(e.message(), "unknown setting");
}

TEST(CaptureScriptErrors, BadSweepValue) {
  CaptureDir dir;
  InputError e = expectLoadError(
      dir, script(json::array({json::object()}), json::parse(R"({"sweep": {"direct.pcf_radius": [1, 2, 99]}})")));
  EXPECT_EQ(e.jsonPath(), "/sweep/direct.pcf_radius/2");
  EXPECT_HAS(e.message(), "out of range");
  e = expectLoadError(dir,
                      script(json::array({json::object()}), json::parse(R"({"sweep": {"tonemap.view": ["x"]}})")));
  EXPECT_EQ(e.jsonPath(), "/sweep/tonemap.view/0");
  e = expectLoadError(dir, script(json::array({json::object()}), json::parse(R"({"sweep": {"nope.key": [1]}})")));
  EXPECT_EQ(e.jsonPath(), "/sweep/nope.key/0");
  EXPECT_HAS(e.message(), "unknown setting \"nope.key\"");
  e = expectLoadError(dir, script(json::array({json::object()}), json::parse(R"({"sweep": {"direct.pcf_radius": 1}})")));
  EXPECT_EQ(e.jsonPath(), "/sweep/direct.pcf_radius");
  e = expectLoadError(dir, script(json::array({json::object()}), json::parse(R"({"sweep": [1]})")));
  EXPECT_EQ(e.jsonPath(), "/sweep");
}

TEST(CaptureScriptErrors, EmptyFramesAndEmptySweepList) {
  CaptureDir dir;
  InputError e = expectLoadError(dir, script(json::array()));
  EXPECT_EQ(e.jsonPath(), "/frames");
  EXPECT_HAS(e.message(), "at least one frame");
  e = expectLoadError(dir, script(json::array({json::object()}), json::parse(R"({"sweep": {"direct.pcf_radius": []}})")));
  EXPECT_EQ(e.jsonPath(), "/sweep/direct.pcf_radius");
  EXPECT_HAS(e.message(), "at least one value");
  e = expectLoadError(dir, json{{"scene", "scene.json"}});
  EXPECT_EQ(e.jsonPath(), "/");
  EXPECT_HAS(e.message(), "missing required key \"frames\"");
}

TEST(CaptureScriptErrors, TooLargeSweep) {
  CaptureDir dir;
  json values = json::array();
  for (int i = 0; i <= 8; ++i) values.push_back(i);
  json res = json::array();
  for (int i = 16; i < 16 + 200; ++i) res.push_back(i);
  json b = json::array();
  for (int i = 0; i < 100; ++i) b.push_back(0.001 * i);
  const InputError e = expectLoadError(
      dir, script(json::array({json::object()}),
                  {{"sweep", {{"direct.pcf_radius", values}, {"light_shadow.resolution", res},
                              {"direct.shadow_bias", b}}}}));
  EXPECT_HAS(e.message(), "more than 100000");
}

TEST(CaptureScriptErrors, TimeAndTiming) {
  CaptureDir dir;
  InputError e = expectLoadError(dir, script(json::array({json::object()}), {{"time_step", -1}}));
  EXPECT_EQ(e.jsonPath(), "/time_step");
  e = expectLoadError(dir, script(json::array({json::object()}), {{"timing", {{"frames", 0}}}}));
  EXPECT_EQ(e.jsonPath(), "/timing/frames");
  e = expectLoadError(dir, script(json::parse(R"([{"time": "now"}])")));
  EXPECT_EQ(e.jsonPath(), "/frames/0/time");
}

TEST(CaptureScriptErrors, MalformedJson) {
  CaptureDir dir;
  const fs::path file = dir.write("capture.json", "{\"scene\": \"scene.json\",\n \"frames\": [}\n");
  try {
    load(file);
    FAIL() << "expected InputError";
  } catch (const InputError& e) {
    EXPECT_EQ(e.file(), file.string());
    EXPECT_HAS(e.message(), "line 2, column 13");
  }
}

TEST(CaptureScript, ExampleCapturesInRepoParse) {
  const fs::path dir = fs::path(ML_SOURCE_DIR) / "scenes" / "captures";
  if (!fs::is_directory(dir)) GTEST_SKIP() << "no scenes/captures";
  int n = 0;
  for (const auto& de : fs::directory_iterator(dir)) {
    if (de.path().extension() != ".json") continue;
    SCOPED_TRACE(de.path().string());
    ++n;
    CaptureScript s;
    ASSERT_NO_THROW(s = load(de.path()));
    EXPECT_FALSE(expandCapture(s).empty());
  }
  EXPECT_GT(n, 0);
}

}  // namespace
}  // namespace ml::app
