// glTF loading through scene JSON: the shared assets load with the expected triangles, materials and
// textures; node transforms, mirroring and degenerate input never produce bad normals.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <string>

#include "SceneTestUtil.h"
#include "core/Error.h"
#include "scene/SceneLoader.h"

namespace ml {
namespace {

namespace fs = std::filesystem;
using test::TempDir;

const fs::path kAssets = fs::path(ML_ASSETS_DIR);

// Loads one glTF file through a minimal scene written next to nothing (absolute path), with an optional
// transform.
Scene loadAsset(const fs::path& gltf, const std::string& transformJson = "") {
  static TempDir dir;
  const std::string text =
      R"({"camera": {"position": [0,0,5], "target": [0,0,0], "up": [0,1,0], "fov_y_deg": 40},
    "objects": [{"type": "gltf", "file": ")" +
      fs::absolute(gltf).string() + "\"" +
      (transformJson.empty() ? "" : ", \"transform\": " + transformJson) + "}]}";
  return loadScene(dir.write("asset.json", text), test::sceneTestRegistry());
}

void expectSane(const Scene& s) {
  for (const Mesh& m : s.meshes) {
    for (const auto& p : m.positions) ASSERT_TRUE(std::isfinite(p.x + p.y + p.z)) << m.name;
    for (const auto& n : m.normals) ASSERT_NEAR(glm::length(n), 1.0f, 1e-4f) << m.name;
    ASSERT_GE(m.material, 0);
    ASSERT_LT(size_t(m.material), s.materials.size());
    const Material& mat = s.materials[size_t(m.material)];
    EXPECT_TRUE(glm::all(glm::greaterThanEqual(mat.albedo, glm::vec3(0.0f))) &&
                glm::all(glm::lessThanEqual(mat.albedo, glm::vec3(1.0f))));
    if (mat.albedoTexture >= 0) {
      ASSERT_LT(size_t(mat.albedoTexture), s.textures.size());
    }
  }
}

TEST(GltfLoader, KhronosBoxAsciiAndBinary) {
  ML_REQUIRE_ASSETS();
  for (const char* name : {"Box.gltf", "Box.glb"}) {
    SCOPED_TRACE(name);
    const Scene s = loadAsset(kAssets / "khronos_box" / name);
    EXPECT_EQ(s.triangleCount(), 12u);
    const Aabb b = s.bounds();
    EXPECT_NEAR(b.lo.x, -0.5f, 1e-5f);
    EXPECT_NEAR(b.hi.z, 0.5f, 1e-5f);
    ASSERT_EQ(s.materials.size(), 1u);
    EXPECT_NEAR(s.materials[0].albedo.r, 0.8f, 1e-5f);
    EXPECT_NEAR(s.materials[0].albedo.g, 0.0f, 1e-5f);
    EXPECT_FALSE(s.hasEmission());
    expectSane(s);
    for (const Mesh& m : s.meshes) test::expectConsistentWinding(m);
  }
}

TEST(GltfLoader, SuzanneHasBaseColourTexture) {
  ML_REQUIRE_ASSETS();
  const Scene s = loadAsset(kAssets / "khronos_suzanne" / "Suzanne.gltf");
  EXPECT_EQ(s.triangleCount(), 3936u);
  ASSERT_EQ(s.textures.size(), 1u);
  const Texture& t = s.textures[0];
  EXPECT_GT(t.width, 0);
  EXPECT_GT(t.height, 0);
  EXPECT_TRUE(t.srgb);
  EXPECT_EQ(t.rgba8.size(), size_t(t.width) * size_t(t.height) * 4);
  EXPECT_NE(t.name.find("Suzanne_BaseColor.png"), std::string::npos) << t.name;
  // Not all one colour: the texture was really decoded.
  EXPECT_TRUE(std::any_of(t.rgba8.begin(), t.rgba8.end(), [&](uint8_t v) { return v != t.rgba8[0]; }));
  ASSERT_EQ(s.meshes.size(), 1u);
  EXPECT_EQ(s.materials[size_t(s.meshes[0].material)].albedoTexture, 0);
  // Texture coordinates were read (not all zero).
  EXPECT_TRUE(std::any_of(s.meshes[0].uvs.begin(), s.meshes[0].uvs.end(),
                          [](const glm::vec2& uv) { return uv != glm::vec2(0.0f); }));
  expectSane(s);
  for (const Mesh& m : s.meshes) test::expectConsistentWinding(m);
}

TEST(GltfLoader, CornellBoxOriginal) {
  ML_REQUIRE_ASSETS();
  const Scene s = loadAsset(kAssets / "cornell_box_original_007" / "cornell_box.gltf");
  EXPECT_EQ(s.triangleCount(), 32u);
  EXPECT_EQ(s.meshes.size(), 16u);
  EXPECT_TRUE(s.hasEmission());
  const glm::vec3 expected = glm::vec3(1.0f, 0.706f, 0.235f) * 17.0f;  // emissiveFactor x emissive strength
  bool found = false;
  for (const Material& m : s.materials) {
    if (m.emission == glm::vec3(0.0f)) continue;
    found = true;
    EXPECT_NEAR(m.emission.r, expected.r, 0.02f);
    EXPECT_NEAR(m.emission.g, expected.g, 0.02f);
    EXPECT_NEAR(m.emission.b, expected.b, 0.02f);
  }
  EXPECT_TRUE(found);
  // The box lies about 10 units down -z, y up, after the file's node rotations.
  const Aabb b = s.bounds();
  EXPECT_NEAR(b.lo.y, -1.0f, 1e-3f);
  EXPECT_NEAR(b.hi.y, 0.99f, 1e-3f);
  EXPECT_NEAR(b.lo.z, -11.04f, 1e-3f);
  EXPECT_NEAR(b.hi.z, -9.01f, 1e-3f);
  // Its floor faces up (walls are single quads facing the inside).
  EXPECT_NEAR(glm::dot(s.meshes[0].normals[0], glm::vec3(0, 1, 0)), 1.0f, 1e-4f);
  expectSane(s);
  for (const Mesh& m : s.meshes) test::expectConsistentWinding(m);
}

TEST(GltfLoader, CornellBoxSuzanneGlb) {
  ML_REQUIRE_ASSETS();
  const Scene s = loadAsset(kAssets / "cornell_box_suzanne_fazil47" / "cornell-box.glb");
  EXPECT_EQ(s.triangleCount(), 1040u);
  EXPECT_EQ(s.meshes.size(), 7u);
  EXPECT_TRUE(s.hasEmission());
  expectSane(s);
}

TEST(GltfLoader, EmissiveStrengths) {
  ML_REQUIRE_ASSETS();
  const Scene s = loadAsset(kAssets / "khronos_emissive_strength_test" / "EmissiveStrengthTest.glb");
  EXPECT_EQ(s.triangleCount(), 90u);
  EXPECT_TRUE(s.hasEmission());
  // Five cubes with the same emissive colour scaled by 1, 2, 4, 8, 16.
  std::vector<float> strengths;
  for (const Material& m : s.materials)
    if (m.emission.b > 0.0f) strengths.push_back(m.emission.b);
  ASSERT_EQ(strengths.size(), 5u);
  std::sort(strengths.begin(), strengths.end());
  for (size_t i = 0; i < strengths.size(); ++i)
    EXPECT_NEAR(strengths[i] / strengths[0], float(1 << i), 1e-4f);
  expectSane(s);
}

TEST(GltfLoader, ObjectTransformAppliesOnTopOfNodes) {
  ML_REQUIRE_ASSETS();
  const Scene s = loadAsset(kAssets / "khronos_box" / "Box.gltf",
                            R"({"translate": [0, 5, 0], "rotate_deg": [0, 0, 1, 90], "scale": [2, 1, 1]})");
  const Aabb b = s.bounds();
  // scale x by 2 -> [-1,1]x[-0.5,0.5]; rotate 90 about z -> x in [-0.5,0.5], y in [-1,1]; translate y by 5.
  EXPECT_NEAR(b.lo.x, -0.5f, 1e-5f);
  EXPECT_NEAR(b.hi.x, 0.5f, 1e-5f);
  EXPECT_NEAR(b.lo.y, 4.0f, 1e-5f);
  EXPECT_NEAR(b.hi.y, 6.0f, 1e-5f);
  for (const Mesh& m : s.meshes) test::expectConsistentWinding(m);
}

// A hand-written glTF: one triangle without normals (flat-computed), under a mirroring node matrix, plus a
// zero-area triangle and a POINTS primitive that is skipped.
TEST(GltfLoader, MirroredNodeFlatNormalsAndDegenerateTriangle) {
  TempDir dir;
  // 4 vertices: a unit right triangle in the xy plane and a repeated point (for the degenerate triangle).
  const float positions[] = {0, 0, 0, 1, 0, 0, 0, 1, 0, 0, 0, 0};
  const uint16_t indices[] = {0, 1, 2, 0, 3, 0};
  std::string bin(reinterpret_cast<const char*>(positions), sizeof(positions));
  bin.append(reinterpret_cast<const char*>(indices), sizeof(indices));
  dir.write("tri.bin", bin);
  dir.write("tri.gltf", R"({
    "asset": {"version": "2.0"},
    "scene": 0,
    "scenes": [{"nodes": [0]}],
    "nodes": [{"children": [1], "matrix": [-1,0,0,0, 0,1,0,0, 0,0,1,0, 0,0,0,1]}, {"mesh": 0}],
    "meshes": [{"name": "tri", "primitives": [
      {"attributes": {"POSITION": 0}, "indices": 1},
      {"attributes": {"POSITION": 0}, "mode": 0}]}],
    "buffers": [{"uri": "tri.bin", "byteLength": 60}],
    "bufferViews": [{"buffer": 0, "byteOffset": 0, "byteLength": 48}, {"buffer": 0, "byteOffset": 48, "byteLength": 12}],
    "accessors": [
      {"bufferView": 0, "componentType": 5126, "count": 4, "type": "VEC3", "min": [0,0,0], "max": [1,1,0]},
      {"bufferView": 1, "componentType": 5123, "count": 6, "type": "SCALAR"}]
  })");
  const Scene s = loadAsset(dir.path() / "tri.gltf");
  ASSERT_EQ(s.meshes.size(), 1u);  // the POINTS primitive was skipped
  const Mesh& m = s.meshes[0];
  EXPECT_EQ(m.name, "objects/0/gltf/tri/0");
  EXPECT_EQ(m.indices.size(), 6u);
  ASSERT_EQ(s.materials.size(), 1u);  // the default material
  EXPECT_EQ(s.materials[0].albedo, glm::vec3(0.8f));
  // Mirrored in x: the triangle now lies at x <= 0; its flat normal (+z before) is still +z and the winding
  // was flipped to stay counter-clockwise around it.
  for (size_t i = 0; i < 3; ++i) {
    EXPECT_LE(m.positions[i].x, 0.0f);
    EXPECT_NEAR(glm::length(m.normals[i] - glm::vec3(0, 0, 1)), 0.0f, 1e-6f);
  }
  test::expectConsistentWinding(m);
  for (const auto& n : m.normals) EXPECT_TRUE(std::isfinite(n.x + n.y + n.z));
}

TEST(GltfLoader, OutOfRangeIndexIsAnInputError) {
  TempDir dir;
  const float positions[] = {0, 0, 0, 1, 0, 0, 0, 1, 0};
  const uint16_t indices[] = {0, 1, 7, 0};  // 7 is out of range; the 4th index pads to 4-byte alignment
  std::string bin(reinterpret_cast<const char*>(positions), sizeof(positions));
  bin.append(reinterpret_cast<const char*>(indices), sizeof(indices));
  dir.write("bad.bin", bin);
  dir.write("bad.gltf", R"({
    "asset": {"version": "2.0"}, "scenes": [{"nodes": [0]}], "nodes": [{"mesh": 0}],
    "meshes": [{"primitives": [{"attributes": {"POSITION": 0}, "indices": 1}]}],
    "buffers": [{"uri": "bad.bin", "byteLength": 44}],
    "bufferViews": [{"buffer": 0, "byteOffset": 0, "byteLength": 36}, {"buffer": 0, "byteOffset": 36, "byteLength": 6}],
    "accessors": [
      {"bufferView": 0, "componentType": 5126, "count": 3, "type": "VEC3", "min": [0,0,0], "max": [1,1,0]},
      {"bufferView": 1, "componentType": 5123, "count": 3, "type": "SCALAR"}]
  })");
  try {
    loadAsset(dir.path() / "bad.gltf");
    FAIL();
  } catch (const InputError& e) {
    EXPECT_EQ(e.jsonPath(), "/objects/0/file");
    EXPECT_NE(std::string(e.what()).find("index 7 out of range"), std::string::npos) << e.what();
  }
}

TEST(GltfLoader, AccessorBeyondItsBufferIsAnInputError) {
  TempDir dir;
  const float positions[] = {0, 0, 0, 1, 0, 0, 0, 1, 0};
  dir.write("short.bin", std::string(reinterpret_cast<const char*>(positions), sizeof(positions)));
  // Claims a million vertices in a 36-byte buffer.
  dir.write("short.gltf", R"({
    "asset": {"version": "2.0"}, "scenes": [{"nodes": [0]}], "nodes": [{"mesh": 0}],
    "meshes": [{"primitives": [{"attributes": {"POSITION": 0}}]}],
    "buffers": [{"uri": "short.bin", "byteLength": 36}],
    "bufferViews": [{"buffer": 0, "byteOffset": 0, "byteLength": 36}],
    "accessors": [{"bufferView": 0, "componentType": 5126, "count": 1000000, "type": "VEC3",
                   "min": [0,0,0], "max": [1,1,0]}]
  })");
  try {
    loadAsset(dir.path() / "short.gltf");
    FAIL();
  } catch (const InputError& e) {
    EXPECT_EQ(e.jsonPath(), "/objects/0/file");
    EXPECT_NE(std::string(e.what()).find("outside its buffer"), std::string::npos) << e.what();
  }
}

}  // namespace
}  // namespace ml
