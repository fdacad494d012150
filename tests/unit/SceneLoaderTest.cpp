// Scene JSON loading: every error path names the file and the JSON pointer; good files give the expected
// scene.
#include <gtest/gtest.h>

#include <algorithm>
#include <filesystem>
#include <string>
#include <vector>

#include "SceneTestUtil.h"
#include "core/Error.h"
#include "scene/SceneLoader.h"

namespace ml {
namespace {

namespace fs = std::filesystem;
using test::sceneTestRegistry;
using test::TempDir;

const fs::path kBadInputDir = fs::path(ML_SOURCE_DIR) / "tests" / "bad_input";
const fs::path kScenesDir = fs::path(ML_SOURCE_DIR) / "scenes";

struct BadSceneCase {
  const char* file;      // under tests/bad_input/
  const char* jsonPath;  // the exact JSON pointer the error must name
  const char* fragment;  // a piece of the message
};

void PrintTo(const BadSceneCase& c, std::ostream* os) { *os << c.file; }

class BadSceneTest : public ::testing::TestWithParam<BadSceneCase> {};

TEST_P(BadSceneTest, NamesFileAndPath) {
  const BadSceneCase& c = GetParam();
  const fs::path file = kBadInputDir / c.file;
  ASSERT_TRUE(fs::exists(file)) << file;
  try {
    loadScene(file, sceneTestRegistry());
    FAIL() << "expected an InputError for " << c.file;
  } catch (const InputError& e) {
    EXPECT_EQ(e.file(), file.string());
    EXPECT_EQ(e.jsonPath(), c.jsonPath) << e.what();
    EXPECT_NE(std::string(e.what()).find(c.fragment), std::string::npos) << e.what();
    // The one-line form: "<file>: <path>: <message>".
    const std::string prefix = file.string() + ": " + (e.jsonPath().empty() ? "" : e.jsonPath() + ": ");
    EXPECT_EQ(std::string(e.what()).rfind(prefix, 0), 0u) << e.what();
  }
}

INSTANTIATE_TEST_SUITE_P(
    BadInput, BadSceneTest,
    ::testing::Values(
        BadSceneCase{"scene_malformed.json", "", "line 4, column"},
        BadSceneCase{"scene_unknown_top_key.json", "/camera_pos", "unknown key"},
        BadSceneCase{"scene_unknown_object_key.json", "/objects/0/radius", "unknown key"},
        BadSceneCase{"scene_wrong_type.json", "/camera/fov_y_deg", "expected a number, got a string"},
        BadSceneCase{"scene_box_size_2.json", "/objects/1/size", "expected 3 numbers"},
        BadSceneCase{"scene_negative_radius.json", "/objects/1/radius", "expected a positive number"},
        BadSceneCase{"scene_unknown_material.json", "/objects/0/material", "unknown material \"blue\""},
        BadSceneCase{"scene_unknown_object_type.json", "/objects/0/type", "unknown value \"cone\""},
        BadSceneCase{"scene_missing_gltf.json", "/objects/1/file", "glTF file not found"},
        BadSceneCase{"scene_broken_gltf.json", "/objects/1/file", "cannot load glTF"},
        BadSceneCase{"scene_zero_rotate_axis.json", "/objects/0/transform/rotate_deg", "rotation axis"},
        BadSceneCase{"scene_light_direction_and_target.json", "/lights/0", "not both"},
        BadSceneCase{"scene_light_no_direction.json", "/lights/0", "missing \"direction\" or \"target\""},
        BadSceneCase{"scene_light_zero_direction.json", "/lights/0/direction", "must not be zero"},
        BadSceneCase{"scene_light_cutoff_range.json", "/lights/0/cutoff_angle_deg", "(0, 85]"},
        BadSceneCase{"scene_light_beam_gt_cutoff.json", "/lights/0/beam_width_deg", "beam width"},
        BadSceneCase{"scene_light_negative_intensity.json", "/lights/0/intensity/1", ">= 0"},
        BadSceneCase{"scene_unknown_render_setting.json", "/render/foo", "unknown setting \"render.foo\""},
        BadSceneCase{"scene_bad_render_value.json", "/render/size", "render.size"},
        BadSceneCase{"scene_bad_render_group_value.json", "/render/direct/pcf_radius", "direct.pcf_radius"},
        BadSceneCase{"scene_bound_not_a_number.json", "/render/vpl_gather/bound", "expected a number or \"inf\""},
        BadSceneCase{"scene_vpl_count_too_many.json", "/render/vpl_sample.count", "out of range [1, 16384]"},
        BadSceneCase{"scene_negative_bound.json", "/render/vpl_gather/bound", "out of range [0, inf]"},
        BadSceneCase{"scene_ssbc_iterations_range.json", "/render/ssbc/iterations", "out of range [0, 4]"},
        BadSceneCase{"scene_media_compensation_iterations_range.json", "/render/media_compensation/iterations",
                     "out of range [0, 4]"},
        BadSceneCase{"scene_media_compensation_transmittance.json", "/render/media_compensation/transmittance",
                     "unknown value \"exact\""},
        BadSceneCase{"scene_vpl_media_count_range.json", "/render/vpl_sample/media_count", "out of range [-1, 8192]"},
        BadSceneCase{"scene_version.json", "/version", "unsupported scene format version 2"},
        BadSceneCase{"scene_missing_camera.json", "/", "missing required key \"camera\""},
        BadSceneCase{"scene_camera_up_parallel.json", "/camera/up", "parallel"},
        BadSceneCase{"scene_camera_fov.json", "/camera/fov_y_deg", "(0, 180)"},
        BadSceneCase{"scene_albedo_range.json", "/materials/white/albedo/0", "out of range"},
        BadSceneCase{"scene_objects_not_array.json", "/objects", "expected an array"},
        BadSceneCase{"scene_quad_negative_size.json", "/objects/0/size/1", "expected a positive number"},
        BadSceneCase{"scene_scatter_size_range.json", "/objects/0/size_range/1", "largest size"},
        BadSceneCase{"scene_bad_scale.json", "/objects/0/transform/scale/1", "expected a positive number"},
        BadSceneCase{"scene_sphere_subdivisions.json", "/objects/1/subdivisions", "out of range [0, 7]"},
        BadSceneCase{"scene_gltf_unknown_override.json", "/objects/1/material",
                     "unknown material \"nope\""},
        BadSceneCase{"scene_anim_unsorted_times.json", "/objects/1/animation/transform/keys/2/time", "increase strictly"},
        BadSceneCase{"scene_anim_value_shape.json", "/lights/0/animation/position/keys/1/value", "expected 3 numbers"},
        BadSceneCase{"scene_anim_transform_value_key.json", "/objects/1/animation/transform/keys/0/value/rotate", "unknown key"},
        BadSceneCase{"scene_anim_camera_up.json", "/camera/animation/up", "cannot be animated"},
        BadSceneCase{"scene_anim_object_material.json", "/objects/0/animation/material", "cannot be animated"},
        BadSceneCase{"scene_anim_light_cutoff.json", "/lights/0/animation/cutoff_angle_deg", "cannot be animated"},
        BadSceneCase{"scene_anim_transform_and_static.json", "/objects/1/transform", "not both"},
        BadSceneCase{"scene_anim_light_direction_and_target.json", "/lights/0/animation/target", "not both"},
        BadSceneCase{"scene_anim_no_keys.json", "/camera/animation/position/keys", "at least one key"},
        BadSceneCase{"scene_anim_interpolation.json", "/camera/animation/fov_y_deg/interpolation", "unknown value"},
        BadSceneCase{"scene_anim_fov_range.json", "/camera/animation/fov_y_deg/keys/1/value", "field of view"},
        BadSceneCase{"scene_anim_negative_intensity.json", "/lights/0/animation/intensity/keys/1/value/1", "intensity must be >= 0"},
        BadSceneCase{"scene_anim_scale_zero.json", "/objects/1/animation/transform/keys/0/value/scale", "positive"},
        BadSceneCase{"scene_anim_duration.json", "/duration", ""}));

TEST(SceneLoader, MissingFile) {
  const fs::path file = kBadInputDir / "no_such_scene.json";
  try {
    loadScene(file, sceneTestRegistry());
    FAIL();
  } catch (const InputError& e) {
    EXPECT_EQ(e.file(), file.string());
    EXPECT_NE(std::string(e.what()).find("cannot open"), std::string::npos);
  }
}

TEST(SceneLoader, BrokenGltfCarriesTinygltfError) {
  try {
    loadScene(kBadInputDir / "scene_broken_gltf.json", sceneTestRegistry());
    FAIL();
  } catch (const InputError& e) {
    // The message names the glTF file and carries tinygltf's own explanation after ours.
    const std::string what = e.what();
    EXPECT_NE(what.find("scene_broken.gltf"), std::string::npos) << what;
    const size_t ours = what.find("cannot load glTF: ");
    ASSERT_NE(ours, std::string::npos);
    EXPECT_GT(what.size(), ours + std::string("cannot load glTF: ").size() + 5) << what;
  }
}

TEST(SceneLoader, ErrorMessageUsesPathAsGiven) {
  // The file string in messages is the caller's spelling, relative paths included.
  TempDir dir;
  dir.write("x.json", R"({"camera": {"position": [0,0,1], "target": [0,0,0], "up": [0,1,0], "fov_y_deg": 40},
    "materials": {"m": {"albedo": [0.5,0.5,0.5]}},
    "objects": [{"type":"quad","material":"m","size":[1,1]},{"type":"quad","material":"m","size":[1,1]},
                {"type":"quad","material":"m","size":[1,1]},{"type":"box","material":"m","size":[1,1]}]})");
  const fs::path cwd = fs::current_path();
  fs::current_path(dir.path());
  try {
    loadScene("x.json", sceneTestRegistry());
    fs::current_path(cwd);
    FAIL();
  } catch (const InputError& e) {
    fs::current_path(cwd);
    EXPECT_STREQ(e.what(), "x.json: /objects/3/size: expected 3 numbers");
  }
}

const char* kCamera =
    R"("camera": {"position": [0, 1, 3.9], "target": [0, 1, 0], "up": [0, 2, 0], "fov_y_deg": 40})";

TEST(SceneLoader, ParsesEverySection) {
  TempDir dir;
  const fs::path file = dir.write("scene.json", std::string(R"({
    "version": 1,
    // comments are allowed
    )") + kCamera + R"(,
    "materials": {
      "zeta": {"albedo": [0.1, 0.2, 0.3]},
      "alpha": {"albedo": [0, 0, 0], "emission": [10, 10, 10]}
    },
    "objects": [
      {"type": "quad", "material": "alpha", "size": [2, 1], "name": "lamp"},
      {"type": "sphere", "material": "zeta", "radius": 0.5, "subdivisions": 1, "inward": true,
       "transform": {"translate": [1, 2, 3], "scale": 2}}
    ],
    "lights": [
      {"type": "spot", "position": [0, 2, 0], "target": [0, 0, 0], "intensity": [1, 2, 3],
       "cutoff_angle_deg": 85, "beam_width_deg": 85},
      {"type": "spot", "name": "side", "position": [1, 1, 1], "direction": [0, 0, -5], "intensity": [0, 0, 0],
       "cutoff_angle_deg": 10, "beam_width_deg": 0}
    ],
    "render": {"size": [320, 240], "direct": {"pcf_radius": 2}, "direct.shadow_bias": 0.004}
  })");
  const Scene s = loadScene(file, sceneTestRegistry());
  EXPECT_EQ(s.file, file);
  EXPECT_FLOAT_EQ(s.camera.fovYDeg, 40.0f);
  EXPECT_EQ(s.camera.up, glm::vec3(0, 1, 0));  // normalised
  ASSERT_EQ(s.materials.size(), 2u);
  EXPECT_EQ(s.materials[0].name, "alpha");  // name order
  EXPECT_EQ(s.materials[1].name, "zeta");
  EXPECT_EQ(s.materials[0].emission, glm::vec3(10.0f));
  EXPECT_EQ(s.materials[1].albedo, glm::vec3(0.1f, 0.2f, 0.3f));
  ASSERT_EQ(s.meshes.size(), 2u);
  EXPECT_EQ(s.meshes[0].name, "lamp");
  EXPECT_EQ(s.meshes[0].material, 0);
  EXPECT_EQ(s.meshes[1].name, "objects/1");
  EXPECT_EQ(s.meshes[1].material, 1);
  EXPECT_EQ(s.meshes[1].indices.size() / 3, 80u);  // 20 * 4^1
  for (size_t i = 0; i < s.meshes[1].positions.size(); ++i) {
    // radius 0.5 scaled by 2, centred at the translation; inward normals
    const glm::vec3 d = s.meshes[1].positions[i] - glm::vec3(1, 2, 3);
    EXPECT_NEAR(glm::length(d), 1.0f, 1e-5f);
    EXPECT_NEAR(glm::dot(s.meshes[1].normals[i], -glm::normalize(d)), 1.0f, 1e-5f);
  }
  EXPECT_EQ(s.triangleCount(), 82u);
  EXPECT_TRUE(s.hasEmission());
  ASSERT_EQ(s.lights.size(), 2u);
  EXPECT_EQ(s.lights[0].name, "lights/0");
  EXPECT_NEAR(glm::length(s.lights[0].direction - glm::vec3(0, -1, 0)), 0.0f, 1e-6f);
  EXPECT_EQ(s.lights[0].intensity, glm::vec3(1, 2, 3));
  EXPECT_FLOAT_EQ(s.lights[0].cutoffAngleDeg, 85.0f);
  EXPECT_EQ(s.lights[1].name, "side");
  EXPECT_EQ(s.lights[1].direction, glm::vec3(0, 0, -1));
  EXPECT_FLOAT_EQ(s.lights[1].beamWidthDeg, 0.0f);
  EXPECT_EQ(s.render.getInt2("render.size"), glm::ivec2(320, 240));
  EXPECT_EQ(s.render.getInt("direct.pcf_radius"), 2);
  EXPECT_FLOAT_EQ(s.render.getFloat("direct.shadow_bias"), 0.004f);
  for (const Mesh& m : s.meshes) test::expectConsistentWinding(m);
}

TEST(SceneLoader, MinimalSceneUsesDefaults) {
  TempDir dir;
  const fs::path file = dir.write("scene.json", std::string("{") + kCamera + R"(, "objects": []})");
  const Scene s = loadScene(file, sceneTestRegistry());
  EXPECT_TRUE(s.meshes.empty());
  EXPECT_TRUE(s.lights.empty());
  EXPECT_TRUE(s.bounds().empty());
  EXPECT_EQ(s.triangleCount(), 0u);
  EXPECT_FALSE(s.hasEmission());
  EXPECT_EQ(s.render.getInt2("render.size"), glm::ivec2(512, 512));
  EXPECT_FALSE(s.render.has("render.size"));
}

TEST(SceneLoader, GltfPathIsRelativeToSceneAndOverrideMaterialApplies) {
  ML_REQUIRE_ASSETS();
  TempDir dir;
  fs::create_directories(dir.path() / "sub");
  fs::copy_file(fs::path(ML_ASSETS_DIR) / "khronos_box" / "Box.glb", dir.path() / "sub" / "Box.glb");
  const fs::path file = dir.write("scene.json", std::string("{") + kCamera + R"(,
    "materials": {"blue": {"albedo": [0, 0, 1]}},
    "objects": [
      {"type": "gltf", "file": "sub/Box.glb", "transform": {"translate": [10, 0, 0]}},
      {"type": "gltf", "file": "sub/Box.glb", "material": "blue", "name": "blue_box"}
    ]})");
  const Scene s = loadScene(file, sceneTestRegistry());
  EXPECT_EQ(s.triangleCount(), 24u);
  ASSERT_EQ(s.meshes.size(), 2u);
  EXPECT_NE(s.meshes[0].material, 0);  // the box's own material, appended after "blue"
  EXPECT_EQ(s.materials[size_t(s.meshes[0].material)].name, "objects/0/gltf/Red");
  EXPECT_EQ(s.meshes[1].material, 0);
  EXPECT_EQ(s.meshes[1].name.rfind("blue_box/gltf/", 0), 0u) << s.meshes[1].name;
  const Aabb b = s.bounds();
  EXPECT_NEAR(b.lo.x, -0.5f, 1e-5f);
  EXPECT_NEAR(b.hi.x, 10.5f, 1e-5f);
}

// The Cornell box of scenes/cornell_spot.json as specified: walls facing the inside, 5 quads + 2 boxes.
TEST(SceneLoader, CornellSpotScene) {
  const Scene s = loadScene(kScenesDir / "cornell_spot.json", sceneTestRegistry());
  EXPECT_EQ(s.triangleCount(), 34u);
  ASSERT_EQ(s.meshes.size(), 7u);
  struct Wall {
    const char* name;
    glm::vec3 normal;
    glm::vec3 point;  // any point of the plane
    const char* material;
  };
  const Wall walls[] = {{"floor", {0, 1, 0}, {0, 0, 0}, "white"},
                        {"ceiling", {0, -1, 0}, {0, 2, 0}, "white"},
                        {"back_wall", {0, 0, 1}, {0, 0, -1}, "white"},
                        {"left_wall", {1, 0, 0}, {-1, 0, 0}, "red"},
                        {"right_wall", {-1, 0, 0}, {1, 0, 0}, "green"}};
  for (const Wall& w : walls) {
    auto it = std::find_if(s.meshes.begin(), s.meshes.end(), [&](const Mesh& m) { return m.name == w.name; });
    ASSERT_NE(it, s.meshes.end()) << w.name;
    EXPECT_EQ(s.materials[size_t(it->material)].name, w.material);
    Aabb b;
    for (size_t i = 0; i < it->positions.size(); ++i) {
      EXPECT_NEAR(glm::length(it->normals[i] - w.normal), 0.0f, 1e-5f) << w.name;
      EXPECT_NEAR(glm::dot(it->positions[i] - w.point, w.normal), 0.0f, 1e-5f) << w.name;
      b.extend(it->positions[i]);
    }
    // Each wall spans [-1, 1] along its in-plane axes ([0, 2] for y).
    const glm::vec3 extent = b.hi - b.lo;
    EXPECT_NEAR(extent.x + extent.y + extent.z, 4.0f, 1e-5f) << w.name;
    test::expectConsistentWinding(*it);
  }
  const Aabb box = s.bounds();
  EXPECT_NEAR(box.lo.x, -1.0f, 1e-5f);
  EXPECT_NEAR(box.hi.y, 2.0f, 1e-5f);
  EXPECT_NEAR(box.lo.z, -1.0f, 1e-5f);
  EXPECT_NEAR(box.hi.z, 1.0f, 1e-5f);
  // Boxes rest on the floor; the tall one reaches 1.2.
  for (const char* name : {"short_box", "tall_box"}) {
    auto it = std::find_if(s.meshes.begin(), s.meshes.end(), [&](const Mesh& m) { return m.name == name; });
    ASSERT_NE(it, s.meshes.end());
    Aabb b;
    for (const auto& p : it->positions) b.extend(p);
    EXPECT_NEAR(b.lo.y, 0.0f, 1e-5f) << name;
    EXPECT_NEAR(b.hi.y, std::string(name) == "tall_box" ? 1.2f : 0.6f, 1e-5f) << name;
    test::expectConsistentWinding(*it);
  }
  ASSERT_EQ(s.lights.size(), 1u);
  EXPECT_EQ(s.lights[0].position, glm::vec3(0, 1.98f, 0));
  EXPECT_EQ(s.lights[0].direction, glm::vec3(0, -1, 0));
  EXPECT_EQ(s.lights[0].intensity, glm::vec3(5.0f));
  EXPECT_FLOAT_EQ(s.lights[0].cutoffAngleDeg, 35.0f);
  EXPECT_FLOAT_EQ(s.lights[0].beamWidthDeg, 25.0f);
  EXPECT_EQ(s.camera.position, glm::vec3(0, 1, 3.9f));
  EXPECT_EQ(s.render.getInt2("render.size"), glm::ivec2(512, 512));
  EXPECT_FALSE(s.hasEmission());
}

TEST(SceneLoader, EveryShippedSceneLoads) {
  ML_REQUIRE_ASSETS();
  size_t count = 0;
  for (const auto& entry : fs::directory_iterator(kScenesDir)) {
    if (!entry.is_regular_file() || entry.path().extension() != ".json") continue;
    SCOPED_TRACE(entry.path().string());
    ++count;
    try {
      const Scene s = loadScene(entry.path(), sceneTestRegistry());
      EXPECT_GT(s.triangleCount(), 0u);
      EXPECT_TRUE(!s.lights.empty() || s.hasEmission()) << "lit by a spot light or an emissive surface";
      // The camera looks at the content: the target lies inside the bounds, the camera outside the content's
      // centre.
      const Aabb b = s.bounds();
      EXPECT_TRUE(glm::all(glm::greaterThanEqual(s.camera.target, b.lo - 1e-3f)) &&
                  glm::all(glm::lessThanEqual(s.camera.target, b.hi + 1e-3f)));
      for (const Mesh& m : s.meshes) {
        for (const auto& n : m.normals) ASSERT_NEAR(glm::length(n), 1.0f, 1e-4f) << m.name;
      }
    } catch (const std::exception& e) {
      ADD_FAILURE() << e.what();
    }
  }
  EXPECT_GE(count, 5u);
}

}  // namespace
}  // namespace ml
