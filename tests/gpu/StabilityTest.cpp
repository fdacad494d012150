// Numerical stability (engine/README.md, Tests): no NaN or Inf in any layer for hard cases; scenes without lights and
// with too many; determinism of a frame.
#include <cstdio>
#include <cstring>
#include <sstream>

#include "GpuTestUtil.h"
#include "core/Error.h"
#include "shared/Lights.h"

namespace ml::gputest {
namespace {

class StabilityGpu : public GpuTest {};
class DeterminismGpu : public GpuTest {};

const glm::ivec2 kSize{40, 36};
const std::vector<std::string> kSmallShadows = {"light_shadow.resolution=64", "vpl_sample.count=128",
                                                "shadow_exact.resolution=16", "rsm.resolution=64"};

// A floor and a back wall, then the given objects and lights (JSON array bodies).
std::string sceneJson(
    const std::string& objects, const std::string& lights,
    const std::string& camera =
        R"({"position": [0, 1, 3], "target": [0, 0.3, 0], "up": [0, 1, 0], "fov_y_deg": 50})") {
  std::ostringstream s;
  s << R"({"version": 1, "camera": )" << camera << R"(,
    "materials": {"white": {"albedo": [0.8, 0.8, 0.8]}, "red": {"albedo": [0.7, 0.1, 0.1]},
                  "glow": {"albedo": [0.5, 0.5, 0.5], "emission": [2, 2, 2]}},
    "objects": [
      {"type": "quad", "name": "floor", "material": "white", "size": [2, 2],
       "transform": {"rotate_deg": [1, 0, 0, -90]}},
      {"type": "quad", "name": "back_wall", "material": "white", "size": [2, 2],
       "transform": {"translate": [0, 1, -1]}})"
    << (objects.empty() ? "" : ",\n") << objects << R"(],
    "lights": [)"
    << lights << "]}";
  return s.str();
}

std::string spot(glm::vec3 position, glm::vec3 direction, float cutoff = 40.0f, float beam = 20.0f) {
  std::ostringstream s;
  s << R"({"type": "spot", "position": [)" << position.x << ", " << position.y << ", " << position.z
    << R"(], "direction": [)" << direction.x << ", " << direction.y << ", " << direction.z
    << R"(], "intensity": [3, 3, 3], "cutoff_angle_deg": )" << cutoff << R"(, "beam_width_deg": )" << beam
    << "}";
  return s.str();
}

// Renders one frame and requires every layer, the shadow maps and the display read-back to be finite.
void expectFinite(const Scene& scene, const Camera& camera, const std::string& what,
                  const std::vector<std::string>& overrides = kSmallShadows) {
  SCOPED_TRACE(what);
  Renderer renderer(scene, makeSettings(scene, kSize, overrides));
  const LayeredImage img = renderLayers(renderer, camera);
  for (const ImageLayer& l : img.layers) EXPECT_EQ(countNonFinite(l), 0u) << "layer " << l.name;
  if (renderer.resources().has("light_shadow.distance")) {
    const gl::Texture& d = renderer.resources().get("light_shadow.distance");
    for (int i = 0; i < d.layers(); ++i) {
      size_t bad = 0;
      for (float v : d.readFloats(i)) bad += !std::isfinite(v);
      EXPECT_EQ(bad, 0u) << "shadow map layer " << i;
    }
  }
  for (const char* name : {"rsm.position", "rsm.normal", "rsm.flux", "shadow_exact.atlas"}) {
    if (!renderer.resources().has(name)) continue;
    const gl::Texture& t = renderer.resources().get(name);
    for (int i = 0; i < std::max(1, t.layers()); ++i) {
      size_t bad = 0;
      for (float v : t.readFloats(i)) bad += !std::isfinite(v);
      EXPECT_EQ(bad, 0u) << name << " layer " << i;
    }
  }
  if (renderer.resources().hasBuffer("vpl_sample.vpls")) {
    const int count = renderer.settings().getInt("vpl_sample.count");
    std::vector<float> v(size_t(count) * 12);
    renderer.resources().getBuffer("vpl_sample.vpls").read(0, v.size() * sizeof(float), v.data());
    size_t bad = 0;
    for (float x : v) bad += !std::isfinite(x);
    EXPECT_EQ(bad, 0u) << "VPL list";
  }
  const DisplayImage display = renderer.readDisplay();
  EXPECT_EQ(display.rgba8.size(), size_t(kSize.x) * kSize.y * 4);
}

std::vector<std::string> withSmall(std::vector<std::string> extra) {
  std::vector<std::string> s = kSmallShadows;
  s.insert(s.end(), extra.begin(), extra.end());
  return s;
}

TEST_F(StabilityGpu, IndirectLightHardCases) {
  // VPLs lie on the very surfaces the G-buffer sees (a VPL on the receiver, coincident points); the spot grazing
  // the floor makes VPLs whose light leaves at grazing angles; bounds from 0 to huge; one VPL; every bounce.
  const Scene box = loadSceneText(sceneJson(
      R"({"type": "box", "material": "red", "size": [0.3, 0.3, 0.3], "transform": {"translate": [0, 0.15, 0]}})",
      spot({0, 1.5f, 0.5f}, {0, -1, -0.3f})));
  for (const std::string b : {"0", "1e-30", "1", "1e30", "3.4e38", "inf"})
    expectFinite(box, box.camera, "bound " + b, withSmall({"vpl_gather.bound=" + b}));
  expectFinite(box, box.camera, "one VPL, 4 bounces", withSmall({"vpl_sample.count=1", "vpl_sample.bounces=4"}));
  expectFinite(box, box.camera, "imperfect bounce RSMs",
               withSmall({"vpl_sample.bounces=4", "vpl_sample.bounce_visibility=ism", "vpl_sample.bounce_points=256",
                          "vpl_gather.bound=inf"}));
  for (const std::string cut : {"0.125", "8"})
    expectFinite(box, box.camera, "micro-rendered bounce RSMs, cut " + cut,
                 withSmall({"vpl_sample.bounces=4", "vpl_sample.bounce_visibility=micro", "vpl_sample.bounce_cut=" + cut,
                            "vpl_gather.bound=inf"}));
  expectFinite(box, box.camera, "4 bounces, uniform, interleave 8",
               withSmall({"vpl_sample.bounces=4", "vpl_sample.strategy=uniform", "vpl_gather.interleave=8",
                          "vpl_gather.bound=inf"}));
  const Scene grazing = loadSceneText(sceneJson("", spot({0, 0.001f, 0}, {1, 0, 0})));
  expectFinite(grazing, grazing.camera, "spot grazing the floor, unbounded",
               withSmall({"vpl_gather.bound=inf", "vpl_sample.bounces=2"}));
  expectFinite(grazing, grazing.camera, "spot grazing the floor, micro-rendered bounce RSMs",
               withSmall({"vpl_gather.bound=inf", "vpl_sample.bounces=3", "vpl_sample.bounce_visibility=micro"}));
  // Imperfect shadow maps: both splats, with and without pull-push, grazing VPLs, a single (mostly empty) map.
  for (const std::string splat : {"raster", "compute"})
    expectFinite(box, box.camera, "ism visibility, " + splat + " splat",
                 withSmall({"vpl_gather.visibility=ism", "ism.splat=" + splat, "ism.points_per_map=1024"}));
  expectFinite(grazing, grazing.camera, "spot grazing the floor, ism without pull-push",
               withSmall({"vpl_gather.visibility=ism", "ism.pull_push=false", "vpl_gather.bound=inf"}));
  expectFinite(box, box.camera, "one VPL, ism",
               withSmall({"vpl_sample.count=1", "vpl_gather.visibility=ism", "ism.tile_size=128", "ism.depth_bias=0"}));
  // A camera touching a lit surface: receivers at the VPLs' positions.
  expectFinite(box, makeCamera({0, 0.001f, 0.3f}, {0, 0, 0.3f}, {0, 0, -1}, 60.0f), "camera on the floor",
               withSmall({"vpl_gather.bound=inf"}));
  expectFinite(box, makeCamera({0, 0.001f, 0.3f}, {0, 0, 0.3f}, {0, 0, -1}, 60.0f), "camera on the floor, ism",
               withSmall({"vpl_gather.bound=inf", "vpl_gather.visibility=ism", "ism.normal_offset=0"}));
}

TEST_F(StabilityGpu, SpotLightOnTheFloor) {
  // Grazing: on the floor, pointing along it; every floor point sees the light at 90 degrees.
  const Scene grazing = loadSceneText(sceneJson("", spot({0, 0, 0}, {1, 0, 0})));
  expectFinite(grazing, grazing.camera, "light on the floor pointing along +x");
  // On the receiver, pointing into it and away from it.
  const Scene down = loadSceneText(sceneJson("", spot({0, 0, 0}, {0, -1, 0})));
  expectFinite(down, down.camera, "light on the floor pointing into it");
  const Scene up = loadSceneText(sceneJson("", spot({0, 0, 0}, {0, 1, 0}, 85.0f, 85.0f)));
  expectFinite(up, up.camera, "light on the floor pointing up, cutoff 85 = beam width");
  // The camera looking straight at the light's position on the floor.
  expectFinite(grazing, makeCamera({0, 0.5f, 0}, {0, 0, 0}, {0, 0, -1}, 20.0f),
               "camera looking at the light");
}

TEST_F(StabilityGpu, SpotLightInsideABox) {
  const std::string box =
      R"({"type": "box", "material": "red", "size": [0.5, 0.5, 0.5],
          "transform": {"translate": [0, 0.5, 0]}})";
  const Scene scene = loadSceneText(sceneJson(box, spot({0, 0.5f, 0}, {0.3f, -1, 0.1f}, 60.0f, 30.0f)));
  expectFinite(scene, scene.camera, "camera outside the box");
  expectFinite(scene, makeCamera({0.1f, 0.6f, 0.15f}, {-0.2f, 0.3f, -0.2f}, {0, 1, 0}, 90.0f),
               "camera inside the box with the light");
}

TEST_F(StabilityGpu, DegenerateGeometry) {
  const std::string objects = R"(
    {"type": "quad", "material": "white", "size": [1e-7, 1e-7], "transform": {"translate": [0, 0.3, 0.2]}},
    {"type": "sphere", "material": "glow", "radius": 1e-6, "subdivisions": 1,
     "transform": {"translate": [0.1, 0.2, 0]}},
    {"type": "box", "material": "red", "size": [1e-6, 0.4, 0.4], "transform": {"translate": [-0.3, 0.2, 0]}},
    {"type": "quad", "material": "red", "size": [0.6, 0.6], "transform": {"translate": [0.3, 0.5, -0.5]}},
    {"type": "quad", "material": "glow", "size": [0.6, 0.6], "transform": {"translate": [0.3, 0.5, -0.5]}},
    {"type": "quad", "material": "white", "size": [0.6, 0.6],
     "transform": {"translate": [0.3, 0.5, -0.5], "rotate_deg": [0, 1, 0, 180]}})";
  Scene scene = loadSceneText(sceneJson(objects, spot({0, 1.5f, 0.5f}, {0, -1, -0.4f})));
  // What a glTF file could hold: zero-area triangles (repeated and collinear vertices) and zero normals on a
  // visible triangle.
  Mesh bad;
  bad.name = "degenerate";
  bad.positions = {{-0.5f, 0.1f, 0.3f},  {-0.5f, 0.1f, 0.3f},  {0.2f, 0.4f, 0.3f},  {0.9f, 0.7f, 0.3f},
                   {-0.6f, 0.05f, 0.5f}, {-0.1f, 0.05f, 0.5f}, {-0.35f, 0.4f, 0.5f}};
  bad.normals = {{0, 0, 1}, {0, 0, 1}, {0, 0, 1}, {0, 0, 1}, {0, 0, 0}, {0, 0, 0}, {0, 0, 0}};
  bad.uvs.assign(bad.positions.size(), glm::vec2(0.0f));
  bad.indices = {0, 1, 2, 0, 2, 3, 1, 1, 1, 4, 5, 6};
  bad.material = 0;
  scene.meshes.push_back(bad);
  expectFinite(scene, scene.camera, "tiny, coincident and zero-area triangles, zero normals");
  expectFinite(scene, makeCamera({0.1f, 0.2f, 0.05f}, {0.1f, 0.2f, 0.0f}, {0, 1, 0}, 30.0f),
               "camera next to the 1e-6 sphere");
}

TEST_F(StabilityGpu, CameraVeryCloseToAWall) {
  const Scene scene = loadSceneText(sceneJson("", spot({0, 1.5f, 0}, {0, -0.5f, -1})));
  for (float gap : {1e-2f, 1.1e-3f, 1e-5f}) {  // the camera's near plane is >= 1 mm
    expectFinite(scene, makeCamera({0, 1, -1 + gap}, {0, 1, -2}, {0, 1, 0}, 40.0f),
                 "camera " + std::to_string(gap) + " m from the back wall");
  }
}

TEST_F(StabilityGpu, NoLights) {
  const Scene scene = loadSceneText(sceneJson(
      R"({"type": "quad", "material": "glow", "size": [0.5, 0.5],
          "transform": {"translate": [0, 0.5, -0.5]}})",
      ""));
  ASSERT_TRUE(scene.lights.empty());
  // Emission seen only (emitters.enabled = false): no light at all. With emitters the glowing quad lights the room
  // through emitter VPLs (EmittersGpu.*).
  Renderer renderer(scene, makeSettings(scene, kSize, {"tonemap.source=light_depth", "emitters.enabled=false"}));
  const std::vector<std::string> passes = renderer.passNames();
  for (const char* absent : {"light_shadow", "direct", "emitters", "vpl_sample", "vpl_gather"})
    EXPECT_EQ(std::count(passes.begin(), passes.end(), absent), 0)
        << absent << " should not run without lights";
  EXPECT_EQ(std::count(passes.begin(), passes.end(), "gbuffer"), 1);
  EXPECT_EQ(passes.back(), "tonemap");
  const LayeredImage img = renderLayers(renderer, scene.camera);
  EXPECT_EQ(countNonFinite(img), 0u);
  const ImageLayer& direct = layer(img, "direct");
  EXPECT_TRUE(std::all_of(direct.data.begin(), direct.data.end(), [](float v) { return v == 0.0f; }));
  // combined is the emission alone.
  const ImageLayer& combined = layer(img, "combined");
  const ImageLayer& emission = layer(img, "emission");
  for (int y = 0; y < kSize.y; ++y)
    for (int x = 0; x < kSize.x; ++x) ASSERT_EQ(rgb(combined, x, y), rgb(emission, x, y)) << x << "," << y;
  EXPECT_NO_THROW(renderer.readDisplay());  // light_depth falls back to combined
}

TEST_F(StabilityGpu, MaximumNumberOfLights) {
  std::string eight;
  for (int i = 0; i < ML_MAX_SPOT_LIGHTS; ++i) {
    const float a = float(i) * 0.785f;
    eight += (i ? ", " : "") + spot({0.6f * std::cos(a), 1.2f + 0.1f * float(i), 0.6f * std::sin(a)},
                                    {-0.3f * std::cos(a), -1, -0.3f * std::sin(a)}, 20.0f + 5.0f * float(i),
                                    i == 3 ? 35.0f : 10.0f);
  }
  const Scene scene = loadSceneText(sceneJson("", eight));
  ASSERT_EQ(scene.lights.size(), size_t(ML_MAX_SPOT_LIGHTS));
  expectFinite(scene, scene.camera, "8 lights");
  {
    Renderer renderer(scene, makeSettings(scene, kSize, kSmallShadows));
    renderer.render(scene.camera, 0, 0.0);
    EXPECT_EQ(renderer.resources().get("light_shadow.distance").layers(), ML_MAX_SPOT_LIGHTS);
  }
  const Scene nine = loadSceneText(sceneJson("", eight + ", " + spot({0, 1.9f, 0}, {0, -1, 0})));
  ASSERT_EQ(nine.lights.size(), size_t(ML_MAX_SPOT_LIGHTS) + 1);
  EXPECT_THROW(Renderer(nine, makeSettings(nine, kSize, kSmallShadows)), InputError);
}

TEST_F(DeterminismGpu, SameFrameTwiceIsBitIdentical) {
  const Scene scene = loadSceneFile(testScene("emissive_spot.json"));
  const Settings settings = makeSettings(scene, {48, 40}, {"tonemap.view=ACES SDR"});
  auto frame = [&](Renderer& r, unsigned index) {
    r.render(scene.camera, index, 0.0);
    return std::pair{r.readLayers(Renderer::layerNames()), r.readDisplay()};
  };
  Renderer a(scene, settings);
  const auto [first, firstDisplay] = frame(a, 0);
  const auto [second, secondDisplay] = frame(a, 0);
  Renderer b(scene, settings);
  const auto [third, thirdDisplay] = frame(b, 0);
  for (const auto* other : {&second, &third}) {
    ASSERT_EQ(first.layers.size(), other->layers.size());
    for (size_t i = 0; i < first.layers.size(); ++i) {
      const auto& x = first.layers[i].data;
      const auto& y = other->layers[i].data;
      ASSERT_EQ(x.size(), y.size());
      EXPECT_EQ(std::memcmp(x.data(), y.data(), x.size() * sizeof(float)), 0)
          << "layer " << first.layers[i].name << " differs between identical frames";
    }
  }
  EXPECT_EQ(firstDisplay.rgba8, secondDisplay.rgba8);
  EXPECT_EQ(firstDisplay.rgba8, thirdDisplay.rgba8);
}

}  // namespace
}  // namespace ml::gputest
