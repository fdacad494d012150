#pragma once
// Helpers shared by the GPU tests (engine/README.md, Tests; "GPU vs CPU"): one headless GL context per test binary
// (debug output on; every GL error fails the test), scene loading, settings, one-frame renders, read-backs in
// image order (row 0 = top), and a small CPU ray caster over the scene's world-space triangles.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <glm/glm.hpp>
#include <glm/gtc/matrix_transform.hpp>
#include <initializer_list>
#include <limits>
#include <memory>
#include <optional>
#include <random>
#include <string>
#include <vector>

#include "gl/Debug.h"
#include "gl/State.h"
#include "image/Image.h"
#include "platform/GlContext.h"
#include "render/BuiltinProperties.h"
#include "render/Renderer.h"
#include "scene/Scene.h"
#include "scene/SceneLoader.h"

namespace ml::gputest {

// -----------------------------------------------------------------------------------------------------------
// Context and fixture

// The one context of this test binary, created on first use (EGL surfaceless or OSMesa on llvmpipe; EGL
// device on a GPU), with GL_KHR_debug output so that GL errors are counted.
inline GlContext& context() {
  static std::unique_ptr<GlContext> ctx = [] {
    GlContextOptions options;
    options.debug = true;
    auto c = createHeadlessContext(options);
    c->makeCurrent();
    // Unknown uniform names are errors and the renderer proves after every pass that no binding is left behind.
    gl::setValidation(true);
    return c;
  }();
  return *ctx;
}

// Every GPU test derives from this: the context is current, the debug error count starts at zero and must
// still be zero at the end (Renderer::render/readLayers already throw on errors; this also catches errors
// raised by object destruction or by the test's own read-backs).
class GpuTest : public ::testing::Test {
 protected:
  void SetUp() override {
    context().makeCurrent();
    gl::resetDebugErrorCount();
  }
  void TearDown() override { EXPECT_EQ(gl::debugErrorCount(), 0u) << "GL debug output reported errors"; }
};

// A GpuTest with a fresh temporary folder `dir` (grids and scenes written by the test), removed afterwards.
class GpuTestWithDir : public GpuTest {
 protected:
  std::filesystem::path dir;
  void SetUp() override {
    GpuTest::SetUp();
    // mkdtemp: unique across test processes started at the same moment (a name from the gtest seed and an unseeded
    // rand() was shared by two processes of ctest -j2, which then read each other's half-written grids).
    std::string pattern = (std::filesystem::temp_directory_path() / "ml_gpu_dir_XXXXXX").string();
    ASSERT_NE(::mkdtemp(pattern.data()), nullptr) << "mkdtemp " << pattern;
    dir = pattern;
  }
  void TearDown() override {
    std::error_code ec;
    std::filesystem::remove_all(dir, ec);
    GpuTest::TearDown();
  }
};

// -----------------------------------------------------------------------------------------------------------
// Scenes and settings

inline std::filesystem::path shippedScene(const std::string& name) {
  return std::filesystem::path(ML_SOURCE_DIR) / "scenes" / name;
}
inline std::filesystem::path testScene(const std::string& name) {
  return std::filesystem::path(ML_SOURCE_DIR) / "tests" / "gpu" / "scenes" / name;
}

inline Scene loadSceneFile(const std::filesystem::path& file) { return loadScene(file, builtinProperties()); }

// Writes `json` to a fresh temporary file, loads it and removes the file.
inline Scene loadSceneText(const std::string& json) {
  static std::mt19937_64 rng{std::random_device{}()};
  const auto dir = std::filesystem::temp_directory_path() / ("ml_gpu_test_" + std::to_string(rng()));
  std::filesystem::create_directories(dir);
  const auto file = dir / "scene.json";
  { std::ofstream(file, std::ios::binary) << json; }
  struct Cleanup {
    std::filesystem::path dir;
    ~Cleanup() {
      std::error_code ec;
      std::filesystem::remove_all(dir, ec);
    }
  } cleanup{dir};
  return loadSceneFile(file);
}

// The scene's render block, then the output size, then "pass.key=value" overrides (as --set).
// The pass tests compare the gather per pixel with CPU formulas, so they use the full-resolution gather: hierarchical
// shading (the program's default) is off here unless a test sets it (GatherScalingTest measures it against this
// path; the golden captures render the program's defaults).
inline Settings makeSettings(const Scene& scene, glm::ivec2 size,
                             const std::vector<std::string>& overrides = {}) {
  Settings s(builtinProperties());
  s.merge(scene.render);
  s.set("render.size", nlohmann::json::array({size.x, size.y}));
  if (!scene.render.has("vpl_gather.hierarchical")) s.set("vpl_gather.hierarchical", false);
  // SSBC is on by default since 2026-12-25 (two iterations at ssbc.scale 4); the pass tests measure the gather and
  // the other passes without it, and the SSBC tests at one receiver per pixel unless they set otherwise.
  if (!scene.render.has("ssbc.iterations")) s.set("ssbc.iterations", 0);
  if (!scene.render.has("ssbc.scale")) s.set("ssbc.scale", 1);
  // The infinite-bounce tail is on by default since 2026-12-25; the pass tests compare vpl_sample.bounces bounces
  // with their truncated closed forms unless they set it.
  if (!scene.render.has("vpl_sample.tail")) s.set("vpl_sample.tail", "off");
  for (const std::string& o : overrides) s.setFromString(o, "test");
  return s;
}

inline Camera makeCamera(glm::vec3 position, glm::vec3 target, glm::vec3 up, float fovYDeg) {
  Camera c;
  c.position = position;
  c.target = target;
  c.up = up;
  c.fovYDeg = fovYDeg;
  return c;
}

// -----------------------------------------------------------------------------------------------------------
// Rendering and read-backs

inline LayeredImage renderLayers(Renderer& renderer, const Camera& camera,
                                 const std::vector<std::string>& names = Renderer::layerNames()) {
  renderer.render(camera, 0, 0.0);
  return renderer.readLayers(names);
}

inline const ImageLayer& layer(const LayeredImage& image, const std::string& name) {
  const ImageLayer* l = image.find(name);
  if (!l) throw std::runtime_error("no layer " + name);
  return *l;
}

// A frame resource (2D texture) as floats in image order (row 0 = top); GL reads are bottom-up.
inline std::vector<float> readResourceTopDown(const Renderer& renderer, const std::string& name,
                                              int* channels) {
  const gl::Texture& tex = renderer.resources().get(name);
  const int nc = gl::channelCount(tex.format());
  const std::vector<float> raw = tex.readFloats();
  std::vector<float> out(raw.size());
  const size_t row = size_t(tex.width()) * nc;
  for (int y = 0; y < tex.height(); ++y)
    std::copy_n(raw.begin() + std::ptrdiff_t(size_t(tex.height() - 1 - y) * row), row,
                out.begin() + std::ptrdiff_t(size_t(y) * row));
  if (channels) *channels = nc;
  return out;
}

inline glm::vec3 rgb(const ImageLayer& l, int x, int y) {
  return {l.at(x, y, 0), l.at(x, y, 1), l.at(x, y, 2)};
}

// -----------------------------------------------------------------------------------------------------------
// CPU camera and ray casting (independent of the renderer's matrices: glm::lookAt + glm::perspective, fov_y,
// pixel centres, row 0 at the top)

struct Ray {
  glm::vec3 origin, direction;  // direction unit length
};

// Through (x + sx, y + sy) in pixels, row 0 at the top; (0.5, 0.5) is the pixel centre.
inline Ray cameraRay(const Camera& camera, glm::ivec2 size, int x, int y, float sx = 0.5f, float sy = 0.5f) {
  const glm::mat4 view = glm::lookAt(camera.position, camera.target, camera.up);
  const glm::mat3 viewToWorld = glm::transpose(glm::mat3(view));  // rotation part inverted
  const float tanHalf = std::tan(glm::radians(camera.fovYDeg) * 0.5f);
  const float aspect = float(size.x) / float(size.y);
  const float ndcX = (float(x) + sx) / float(size.x) * 2.0f - 1.0f;
  const float ndcY = 1.0f - (float(y) + sy) / float(size.y) * 2.0f;
  const glm::vec3 d = viewToWorld * glm::vec3(ndcX * tanHalf * aspect, ndcY * tanHalf, -1.0f);
  return {camera.position, glm::normalize(d)};
}

struct Triangle {
  glm::vec3 a, b, c;
  int mesh = 0;
};

inline std::vector<Triangle> sceneTriangles(const Scene& scene) {
  std::vector<Triangle> out;
  for (size_t m = 0; m < scene.meshes.size(); ++m) {
    const Mesh& mesh = scene.meshes[m];
    for (size_t i = 0; i + 2 < mesh.indices.size(); i += 3)
      out.push_back({mesh.positions[mesh.indices[i]], mesh.positions[mesh.indices[i + 1]],
                     mesh.positions[mesh.indices[i + 2]], int(m)});
  }
  return out;
}

// Möller–Trumbore in double precision; the ray parameter t of the hit, or nothing.
inline std::optional<double> intersect(const Triangle& tri, const glm::dvec3& o, const glm::dvec3& d) {
  const glm::dvec3 a(tri.a), b(tri.b), c(tri.c);
  const glm::dvec3 e1 = b - a, e2 = c - a;
  const glm::dvec3 p = glm::cross(d, e2);
  const double det = glm::dot(e1, p);
  if (std::abs(det) < 1e-300) return std::nullopt;
  const double inv = 1.0 / det;
  const glm::dvec3 s = o - a;
  const double u = glm::dot(s, p) * inv;
  if (u < 0.0 || u > 1.0) return std::nullopt;
  const glm::dvec3 q = glm::cross(s, e1);
  const double v = glm::dot(d, q) * inv;
  if (v < 0.0 || u + v > 1.0) return std::nullopt;
  return glm::dot(e2, q) * inv;
}

struct Hit {
  double t = std::numeric_limits<double>::infinity();
  int triangle = -1;
  bool valid() const { return triangle >= 0; }
};

inline Hit closestHit(const std::vector<Triangle>& tris, const glm::dvec3& o, const glm::dvec3& d,
                      double tMin = 0.0) {
  Hit h;
  for (size_t i = 0; i < tris.size(); ++i) {
    const auto t = intersect(tris[i], o, d);
    if (t && *t > tMin && *t < h.t) {
      h.t = *t;
      h.triangle = int(i);
    }
  }
  return h;
}

// Is anything hit strictly between tMin and tMax along o + t d?
inline bool occluded(const std::vector<Triangle>& tris, const glm::dvec3& o, const glm::dvec3& d, double tMin,
                     double tMax) {
  for (const Triangle& tri : tris) {
    const auto t = intersect(tri, o, d);
    if (t && *t > tMin && *t < tMax) return true;
  }
  return false;
}

inline glm::dvec3 triangleNormal(const Triangle& t) {
  return glm::normalize(glm::cross(glm::dvec3(t.b) - glm::dvec3(t.a), glm::dvec3(t.c) - glm::dvec3(t.a)));
}

// |gpu - cpu| relative to |cpu|, with an absolute floor for values near zero.
inline double relativeError(double gpu, double cpu, double floor) {
  return std::abs(gpu - cpu) / std::max(std::abs(cpu), floor);
}

}  // namespace ml::gputest
