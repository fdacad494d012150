// The frame as a graph (engine/README.md): a pass registered from this test binary alone (no edit under
// engine/render/) appears in the EXR layers, in `manylights passes --json` and as a tonemap.source; shader
// reloads give the same frame bit for bit for every pass; bindings are undone between passes (checked from GL's
// own state); unknown uniform names are errors; GPU times are read back without stalling the frame.
#include <cstring>
#include <set>

#include "core/Error.h"

#include "GpuTestUtil.h"
#include "gl/Program.h"
#include "gl/State.h"
#include "passes/Pass.h"
#include "passes/common/TargetFramebuffer.h"
#include "render/BuiltinPasses.h"
#include "render/RenderGraph.h"
#include "shared/Bindings.h"
#include "shared/Views.h"

namespace ml::gputest {
namespace {

// The toy pass: clears its own screen-sized output to a constant (no shader, nothing but the GL layer). Enabled
// only with toy.enabled, so the other tests' frames do not change.
constexpr float kToyValue[4] = {0.25f, 0.5f, 2.0f, 1.0f};

class ToyPass final : public Pass {
 public:
  void setup(const FrameContext&) override {}
  void execute(const FrameContext& c) override {
    const gl::Texture& out = c.resources.get("toy.constant");
    const gl::Framebuffer& fb = mTarget.get({&out}, nullptr, "toy.constant");
    gl::clearColor(fb, 0, glm::vec4(kToyValue[0], kToyValue[1], kToyValue[2], kToyValue[3]));
  }
  bool reloadShaders() override { return true; }

 private:
  TargetFramebuffer mTarget;
};

PassDescriptor toyDescriptor() {
  PassDescriptor d;
  d.name = "toy";
  d.summary = "a constant layer (test pass)";
  d.create = [] { return std::make_unique<ToyPass>(); };
  d.registerSettings = [](PropertyRegistry& r, const PassRegistry&) {
    r.addBool("toy.enabled", false, "run the test's toy pass");
  };
  d.enabled = [](const Scene&, const Settings& s) { return s.getBool("toy.enabled"); };
  d.inputs = {{"gbuffer.position"}};  // read only to be ordered after the G-buffer
  d.outputs = {{"toy.constant", ResourceKind::Texture2D, gl::Format::RGBA32F, SizeRule::screen(), "a constant",
                LayerInfo{"toy_constant", {"R", "G", "B", "A"}, "the toy pass's constant"},
                {{"toy_constant", ML_VIEW_RADIANCE, 0, "the toy pass's constant"}}}};
  return d;
}

// Registered before main(), so before the first Settings: the one line a new pass needs.
const bool kToyRegistered = (addPass(toyDescriptor()), true);

class RenderGraphGpu : public GpuTest {};

TEST_F(RenderGraphGpu, ToyPassFromTheTestBinaryIsALayerAViewAndInPassesJson) {
  ASSERT_TRUE(kToyRegistered);
  const Scene scene = loadSceneFile(shippedScene("cornell_spot.json"));
  const Settings settings = makeSettings(scene, {24, 16}, {"toy.enabled=true", "vpl_sample.count=16"});

  // passes --json (the same function the subcommand prints)
  const FrameGraph graph = buildFrameGraph(builtinPasses(), scene, settings);
  const nlohmann::json j = frameGraphJson(builtinPasses(), graph, "cornell_spot.json");
  bool inPasses = false, inLayers = false, inViews = false;
  for (const auto& p : j["passes"])
    if (p["name"] == "toy") {
      inPasses = true;
      EXPECT_EQ(p["outputs"][0]["layer"]["name"], "toy_constant");
      EXPECT_EQ(p["inputs"][0]["from"], "gbuffer");
      EXPECT_EQ(p["settings"], nlohmann::json::array({"toy.enabled"}));
    }
  for (const auto& l : j["layers"]) inLayers = inLayers || l["name"] == "toy_constant";
  for (const auto& v : j["views"]) inViews = inViews || v["name"] == "toy_constant";
  EXPECT_TRUE(inPasses && inLayers && inViews);

  // an EXR layer, and a tonemap.source
  const auto& layers = Renderer::layerNames();
  EXPECT_NE(std::find(layers.begin(), layers.end(), "toy_constant"), layers.end());
  const auto& choices = builtinProperties().find("tonemap.source")->choices;
  EXPECT_NE(std::find(choices.begin(), choices.end(), "toy_constant"), choices.end());

  Settings shown = settings;
  shown.set("tonemap.source", "toy_constant");
  Renderer renderer(scene, shown);
  const std::vector<std::string> names = renderer.passNames();
  ASSERT_NE(std::find(names.begin(), names.end(), "toy"), names.end());
  const LayeredImage img = renderLayers(renderer, scene.camera, {"toy_constant", "combined"});
  const ImageLayer& toy = layer(img, "toy_constant");
  for (int y = 0; y < toy.height; ++y)
    for (int x = 0; x < toy.width; ++x)
      for (int k = 0; k < 4; ++k) ASSERT_EQ(toy.at(x, y, k), kToyValue[k]) << x << "," << y;
  // tonemap shows it: a constant display image (sRGB of the constant), unlike the combined image.
  const DisplayImage display = renderer.readDisplay();
  for (size_t i = 0; i + 3 < display.rgba8.size(); i += 4)
    ASSERT_EQ(std::memcmp(&display.rgba8[i], &display.rgba8[0], 4), 0) << "pixel " << i / 4;

  // Off by default: not in the frame, its layer reads as zeros.
  Renderer off(scene, makeSettings(scene, {24, 16}, {"vpl_sample.count=16"}));
  const std::vector<std::string> offNames = off.passNames();
  EXPECT_EQ(std::find(offNames.begin(), offNames.end(), "toy"), offNames.end());
}

// Every layer and the display image, bit for bit.
void expectIdentical(const LayeredImage& a, const LayeredImage& b, const std::string& what) {
  ASSERT_EQ(a.layers.size(), b.layers.size());
  for (size_t l = 0; l < a.layers.size(); ++l) {
    const ImageLayer &x = a.layers[l], &y = b.layers[l];
    ASSERT_EQ(x.data.size(), y.data.size());
    size_t differing = 0;
    for (size_t i = 0; i < x.data.size(); ++i) differing += std::memcmp(&x.data[i], &y.data[i], sizeof(float)) != 0;
    EXPECT_EQ(differing, 0u) << what << ": layer " << x.name << " differs after the reload";
  }
}

TEST_F(RenderGraphGpu, ShaderReloadGivesTheSameFrameBitForBitForEveryPass) {
  const Scene scene = loadSceneFile(shippedScene("cornell_spot.json"));
  // Together these run every built-in pass and every program of each (both splats, both bounce RSM kinds, both
  // SSBC integrators, both display views, the overlay, micro-rendering).
  const std::vector<std::vector<std::string>> configs = {
      {"vpl_sample.count=32", "ssbc.iterations=2", "vpl_overlay.show=true", "tonemap.view=ACES SDR"},
      {"vpl_sample.count=32", "vpl_gather.visibility=ism", "vpl_sample.bounce_visibility=ism", "ssbc.iterations=1",
       "ssbc.integrator=brute", "tonemap.source=ism_atlas"},
      {"vpl_sample.count=32", "vpl_gather.visibility=ism", "ism.splat=raster", "vpl_gather.interleave=2",
       "tonemap.source=rsm"},
      {"vpl_sample.count=32", "vpl_gather.visibility=micro", "tonemap.source=micro_atlas"},
  };
  std::set<std::string> covered;
  // The media passes: cornell_smoke (needs ../shared/assets), both integrators and both shadow modes.
  const bool assets = std::filesystem::is_directory(ML_ASSETS_DIR);
  std::optional<Scene> smoke;
  if (assets) smoke.emplace(loadSceneFile(shippedScene("cornell_smoke.json")));
  std::vector<std::pair<const Scene*, std::vector<std::string>>> runs;
  for (const auto& o : configs) runs.push_back({&scene, o});
  // The emitters: the integrating sphere lit by an emissive patch (no spot light), its first bounce both ways.
  const Scene emitterScene = loadSceneFile(shippedScene("integrating_sphere_emitter.json"));
  runs.push_back({&emitterScene, {"vpl_sample.count=32", "emitters.count=16", "vpl_sample.bounce_visibility=ism",
                                  "tonemap.source=emitter_direct"}});
  runs.push_back({&emitterScene, {"vpl_sample.count=32", "emitters.count=16", "render.samples=2",
                                  "tonemap.source=combined"}});
  if (smoke) {
    runs.push_back({&*smoke, {"vpl_sample.count=16", "media.integrator=brute", "tonemap.source=avsm"}});
    runs.push_back({&*smoke, {"vpl_sample.count=16", "media.integrator=epipolar", "media.transmittance=raymarch",
                              "tonemap.source=epipolar_samples"}});
    runs.push_back({&*smoke, {"vpl_sample.count=16", "media.vpl_transmittance=atlas", "vpl_gather.visibility=ism",
                              "media_compensation.transmittance=average", "tonemap.source=media_compensation_heat"}});
  }
  for (const auto& [runScene, overrides] : runs) {
    Renderer renderer(*runScene, makeSettings(*runScene, {40, 32}, overrides));
    for (const auto& n : renderer.passNames()) covered.insert(n);
    const LayeredImage before = renderLayers(renderer, runScene->camera);
    const DisplayImage beforeDisplay = renderer.readDisplay();
    ASSERT_TRUE(renderer.reloadShaders());
    const LayeredImage after = renderLayers(renderer, runScene->camera);
    const DisplayImage afterDisplay = renderer.readDisplay();
    expectIdentical(before, after, overrides.back());
    EXPECT_EQ(beforeDisplay.rgba8, afterDisplay.rgba8) << overrides.back() << ": display differs after the reload";
    // The frame is not trivially black (a reload that broke every program would be "identical" too).
    double sum = 0.0;
    for (float v : layer(after, "combined").data) sum += v;
    EXPECT_GT(sum, 1.0);
  }
  for (const PassDescriptor& d : builtinPasses().all()) {
    const bool media = d.name == "media_grid" || d.name == "avsm" || d.name == "media_single" ||
                       d.name == "media_vpl" || d.name == "media_compensation" || d.name == "vpl_transmittance";
    if (d.name != "toy" && (assets || !media)) {
      EXPECT_TRUE(covered.count(d.name)) << "no configuration runs " << d.name;
    }
  }
}

TEST_F(RenderGraphGpu, BindingCheckSeesWhatIsLeftBound) {
  gl::resetBindings();
  EXPECT_NO_THROW(gl::checkBindingsClear("at the start"));
  gl::Texture t(gl::Format::RGBA8, 4, 4, 0, gl::Filter::Nearest, "leftover");
  t.bind(ML_UNIT_SOURCE);
  try {
    gl::checkBindingsClear("after a leaky pass");
    ADD_FAILURE() << "a texture left on a unit was not reported";
  } catch (const RuntimeError& e) {
    EXPECT_NE(std::string(e.what()).find("unit " + std::to_string(ML_UNIT_SOURCE)), std::string::npos) << e.what();
  }
  gl::Buffer b(64, nullptr, "leftover buffer");
  b.bindStorage(ML_BINDING_VPLS);
  EXPECT_THROW(gl::checkBindingsClear("after a leaky pass"), RuntimeError);
  gl::resetBindings();  // undoes both
  EXPECT_NO_THROW(gl::checkBindingsClear("after the reset"));
}

TEST_F(RenderGraphGpu, UnknownUniformNameIsAnErrorUnderValidation) {
  gl::Program program({{gl::Stage::Vertex, "common/fullscreen.vert"},
                       {gl::Stage::Fragment, "passes/composite/composite.frag"}},
                      "", "composite (test)");
  EXPECT_NO_THROW(program.set("uPresent", 0));
  EXPECT_TRUE(program.declares("uPresent"));
  EXPECT_THROW(program.set("uPresnt", 0), RuntimeError);
  gl::setValidation(false);
  EXPECT_NO_THROW(program.set("uPresnt", 0));  // release builds: ignored, as GL does
  gl::setValidation(true);
}

TEST_F(RenderGraphGpu, GpuTimesAreReadBackWithoutWaitingAndWaitForTimingsGivesThisFrame) {
  const Scene scene = loadSceneFile(shippedScene("cornell_spot.json"));
  Renderer renderer(scene, makeSettings(scene, {24, 16}, {"vpl_sample.count=16"}));
  for (unsigned f = 0; f < 3; ++f) {
    const FrameTimings t = renderer.render(scene.camera, f, 0.0);
    if (t.gpuFrame) {
      EXPECT_LE(*t.gpuFrame, f);  // this frame's, or an earlier one's
    }
  }
  const FrameTimings done = renderer.waitForTimings();
  ASSERT_TRUE(done.gpuFrame.has_value());
  EXPECT_EQ(*done.gpuFrame, 2u);
  std::vector<std::string> timed;
  for (const auto& [name, ms] : done.passMs) {
    timed.push_back(name);
    EXPECT_GE(ms, 0.0);
  }
  EXPECT_EQ(timed, renderer.passNames());
}

TEST_F(RenderGraphGpu, FrameStateBlocksHoldTheCamera) {
  // The View block is what gbuffer's view depth is computed from: a pixel's depth equals the CPU dot product of
  // (position - camera) and the camera's forward axis.
  const Scene scene = loadSceneFile(shippedScene("cornell_spot.json"));
  Renderer renderer(scene, makeSettings(scene, {32, 32}, {"vpl_gather.enabled=false"}));
  const LayeredImage img = renderLayers(renderer, scene.camera, {"depth"});
  int channels = 0;
  const std::vector<float> position = readResourceTopDown(renderer, "gbuffer.position", &channels);
  const glm::vec3 forward = glm::normalize(scene.camera.target - scene.camera.position);
  int checked = 0;
  for (int y = 0; y < 32; ++y)
    for (int x = 0; x < 32; ++x) {
      const float* p = &position[size_t(y * 32 + x) * size_t(channels)];
      if (p[3] == 0.0f) continue;
      const float cpu = glm::dot(glm::vec3(p[0], p[1], p[2]) - scene.camera.position, forward);
      EXPECT_NEAR(layer(img, "depth").at(x, y, 0), cpu, 1e-4f * std::abs(cpu) + 1e-6f);
      ++checked;
    }
  EXPECT_GT(checked, 500);
}

}  // namespace
}  // namespace ml::gputest
