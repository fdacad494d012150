// Emissive surfaces as many lights (engine/README.md, Formulas "Emitters") and render.samples (the box filter):
// the integrating sphere lit by an emissive patch against its closed form, the frame of a scene lit only by
// emitters, anti-aliased coverage against the exact area, and hard emitters that must stay finite.
#include <cmath>
#include <cstdio>

#include "GpuTestUtil.h"

namespace ml::gputest {
namespace {

class EmittersGpu : public GpuTest {};
constexpr double kPi = 3.14159265358979323846;

double mean(const ImageLayer& l, int channel) {
  double s = 0.0;
  const size_t c = l.channels.size();
  for (size_t i = size_t(channel); i < l.data.size(); i += c) s += l.data[i];
  return s / double(l.data.size() / c);
}

// Every pixel on the sphere (a diffuse VPL on the wall of a sphere of radius R lights every point of it with
// G = 1/(4R²), whatever their positions): E = Φ/(4πR²) from the patch, ρ E (1 − ρ^B)/(1 − ρ) more from B bounces.
TEST_F(EmittersGpu, IntegratingSphereLitByAnEmissivePatchIsAnalytic) {
  const Scene scene = loadSceneFile(shippedScene("integrating_sphere_emitter.json"));
  ASSERT_TRUE(scene.lights.empty());
  const double rho = 0.5, radius = 1.0;
  const double power = kPi * 400.0 * 0.05 * 0.05;  // π L_e A of the 5 cm patch
  const double e0 = power / (4.0 * kPi * radius * radius);
  const glm::ivec2 size(40, 40);
  for (const char* visibility : {"none", "exact"}) {
    for (int bounces : {1, 3}) {
      Renderer renderer(scene, makeSettings(scene, size, {"vpl_sample.count=2048", "emitters.count=1024",
                                                          "vpl_gather.bound=inf",
                                                          std::string("vpl_gather.visibility=") + visibility,
                                                          "vpl_sample.bounces=" + std::to_string(bounces)}));
      const LayeredImage img = renderLayers(renderer, scene.camera, {"emitter_direct", "indirect", "direct"});
      const ImageLayer& d = layer(img, "emitter_direct");
      double lo = 1e30, hi = 0.0;
      for (size_t i = 0; i < d.data.size(); i += 4) lo = std::min(lo, double(d.data[i])), hi = std::max(hi, double(d.data[i]));
      const double direct = mean(d, 0) * kPi / rho, indirect = mean(layer(img, "indirect"), 0) * kPi / rho;
      const double expectedIndirect = e0 * rho * (1.0 - std::pow(rho, bounces)) / (1.0 - rho);
      std::printf("sphere + emissive patch, visibility %s, %d bounce(s): E direct %.5f / %.5f (%.4f), indirect "
                  "%.5f / %.5f (%.4f)\n",
                  visibility, bounces, direct, e0, direct / e0, indirect, expectedIndirect, indirect / expectedIndirect);
      // The patch floats 2 mm above the wall (0.2 % more G where the camera looks).
      EXPECT_NEAR(direct / e0, 1.0, 0.01) << visibility;
      EXPECT_LT((hi - lo) / hi, 0.02) << "uniform over the wall";
      EXPECT_NEAR(indirect / expectedIndirect, 1.0, 0.015) << visibility << ", " << bounces << " bounces";
      EXPECT_EQ(mean(layer(img, "direct"), 0), 0.0) << "no spot light, no spot direct light";
    }
  }
}

TEST_F(EmittersGpu, SceneLitOnlyByEmittersBuildsNoSpotPasses) {
  const Scene scene = loadSceneFile(shippedScene("integrating_sphere_emitter.json"));
  Renderer renderer(scene, makeSettings(scene, {16, 16}));
  const std::vector<std::string> passes = renderer.passNames();
  auto has = [&](const std::string& p) { return std::find(passes.begin(), passes.end(), p) != passes.end(); };
  EXPECT_TRUE(has("emitters") && has("vpl_sample") && has("vpl_gather"));
  EXPECT_FALSE(has("light_shadow") || has("direct") || has("rsm"));
  // emitters.enabled = false: emission is only seen, nothing is lit.
  Renderer off(scene, makeSettings(scene, {16, 16}, {"emitters.enabled=false"}));
  const std::vector<std::string> none = off.passNames();
  EXPECT_EQ(std::find(none.begin(), none.end(), "vpl_sample"), none.end());
  EXPECT_EQ(std::find(none.begin(), none.end(), "emitters"), none.end());
}

// An emissive square facing the camera covers exactly (w/2)² of the image (fov 90°, 1 m away): the box filter's
// average of the emission layer is L times that fraction; one sample at each pixel centre rounds the edges.
TEST_F(EmittersGpu, RenderSamplesConvergeToTheCoveredArea) {
  const std::string json = R"({"version": 1,
    "camera": {"position": [0, 0, 1], "target": [0, 0, 0], "up": [0, 1, 0], "fov_y_deg": 90},
    "materials": {"glow": {"albedo": [0, 0, 0], "emission": [1, 1, 1]}},
    "objects": [{"type": "quad", "material": "glow", "size": [1.3, 1.3]}],
    "render": {"size": [32, 32]}})";
  const Scene scene = loadSceneText(json);
  const double exact = 0.65 * 0.65;
  auto covered = [&](int samples) {
    Renderer r(scene, makeSettings(scene, {32, 32}, {"render.samples=" + std::to_string(samples)}));
    return mean(layer(renderLayers(r, scene.camera, {"emission"}), "emission"), 0);
  };
  const double one = covered(1), sixteen = covered(16), sixtyFour = covered(64);
  std::printf("emissive square: covered fraction 1 sample %.5f, 16 samples %.5f, 64 samples %.5f, exact %.5f\n", one,
              sixteen, sixtyFour, exact);
  EXPECT_GT(std::abs(one / exact - 1.0), 0.01) << "the centre sample rounds 20.8 px to 21";
  EXPECT_NEAR(sixteen / exact, 1.0, 0.004);
  EXPECT_NEAR(sixtyFour / exact, 1.0, 0.001);
}

// Hard emitters: zero area, facing away from everything, 1e6 radiance, the only light an emitter seen at a grazing
// angle; with new VPL sets per sample too. Every layer finite.
TEST_F(EmittersGpu, HardEmittersStayFinite) {
  const std::string room = R"(
      {"type": "quad", "name": "floor", "material": "white", "size": [2, 2], "transform": {"rotate_deg": [1, 0, 0, -90]}},
      {"type": "quad", "name": "back", "material": "white", "size": [2, 2], "transform": {"translate": [0, 1, -1]}})";
  const std::vector<std::pair<std::string, std::string>> cases = {
      // Collapsed to a segment after loading (the loader refuses a zero size).
      {"zero area", R"({"type": "quad", "material": "glow", "size": [0.5, 0.5], "transform": {"translate": [0, 1, 0]}})"},
      {"facing away", R"({"type": "quad", "material": "glow", "size": [0.5, 0.5],
                          "transform": {"translate": [0, 1.5, 0], "rotate_deg": [1, 0, 0, -90]}})"},
      {"1e6", R"({"type": "quad", "material": "hot", "size": [0.1, 0.1],
                  "transform": {"translate": [0, 1.2, 0], "rotate_deg": [1, 0, 0, 90]}})"},
      {"grazing", R"({"type": "quad", "material": "glow", "size": [1, 1],
                      "transform": {"translate": [0, 0.01, 0], "rotate_deg": [1, 0, 0, -89.9]}})"},
  };
  for (const auto& [name, object] : cases) {
    Scene scene = loadSceneText(R"({"version": 1,
      "camera": {"position": [0, 0.02, 3], "target": [0, 0.02, 0], "up": [0, 1, 0], "fov_y_deg": 50},
      "materials": {"white": {"albedo": [0.8, 0.8, 0.8]}, "glow": {"albedo": [0.5, 0.5, 0.5], "emission": [3, 3, 3]},
                    "hot": {"albedo": [0.5, 0.5, 0.5], "emission": [1e6, 1e6, 1e6]}},
      "objects": [)" + room + ",\n" + object + R"(]})");
    if (name == "zero area")
      for (glm::vec3& p : scene.meshes.back().positions) p.x = 0.0f;
    for (const char* extra : {"ssbc.iterations=2", "render.resample_vpls=true"}) {
      Renderer r(scene, makeSettings(scene, {24, 20}, {"vpl_sample.count=64", "emitters.count=64", "render.samples=2",
                                                       "shadow_exact.resolution=8", extra}));
      const LayeredImage img = renderLayers(r, scene.camera, Renderer::layerNames());
      for (const ImageLayer& l : img.layers) {
        size_t bad = 0;
        for (float v : l.data) bad += !std::isfinite(v);
        EXPECT_EQ(bad, 0u) << name << ", " << extra << ": layer " << l.name;
      }
    }
  }
}

}  // namespace
}  // namespace ml::gputest
