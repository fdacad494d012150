// gbuffer pass vs CPU ray casting through each pixel centre: coverage, position (from the depth layer and
// from gbuffer.position), camera-facing normals, albedo and emission.
#include <cstdio>

#include "GpuTestUtil.h"

namespace ml::gputest {
namespace {

class GBufferPassGpu : public GpuTest {};

// A quad facing the camera, an emissive quad behind it whose normal points away from the camera (two-sided
// shading flips it), and a tilted quad in front; no lights.
const char* kQuadsScene = R"({
  "version": 1,
  "camera": {"position": [0, 0, 2], "target": [0, 0, 0], "up": [0, 1, 0], "fov_y_deg": 40},
  "materials": {
    "a": {"albedo": [0.2, 0.5, 0.8]},
    "b": {"albedo": [0.9, 0.1, 0.3], "emission": [1.5, 2.5, 0.25]},
    "c": {"albedo": [0.05, 0.33, 0.61]}
  },
  "objects": [
    {"type": "quad", "name": "a", "material": "a", "size": [0.8, 0.6],
     "transform": {"translate": [-0.2, 0.1, 0]}},
    {"type": "quad", "name": "b", "material": "b", "size": [1.2, 1.0],
     "transform": {"translate": [0.4, -0.2, -1], "rotate_deg": [0, 1, 0, 180]}},
    {"type": "quad", "name": "c", "material": "c", "size": [0.6, 0.6],
     "transform": {"translate": [-0.45, -0.45, 0.3], "rotate_deg": [0.8, 0.6, 0, 35]}}
  ]
})";

TEST_F(GBufferPassGpu, LayersMatchCpuRayCasting) {
  const Scene scene = loadSceneText(kQuadsScene);
  const glm::ivec2 size{47, 41};  // odd, non-square: catches row flips and aspect mistakes
  Renderer renderer(scene, makeSettings(scene, size));
  const Camera& camera = scene.camera;
  const LayeredImage img = renderLayers(renderer, camera, {"depth", "normal", "albedo", "emission"});
  int nc = 0;
  const std::vector<float> position = readResourceTopDown(renderer, "gbuffer.position", &nc);
  ASSERT_EQ(nc, 4);
  const ImageLayer& depth = layer(img, "depth");
  const ImageLayer& normal = layer(img, "normal");
  const ImageLayer& albedo = layer(img, "albedo");
  const ImageLayer& emission = layer(img, "emission");
  const std::vector<Triangle> tris = sceneTriangles(scene);
  const glm::dvec3 forward = glm::normalize(glm::dvec3(camera.target - camera.position));
  const double halfUlp = std::ldexp(1.0, -10);  // half floats: 11-bit significand (either rounding mode)

  int checked = 0, covered = 0, edge = 0;
  double maxPosErr = 0.0, maxNormalErr = 0.0, maxAlbedoErr = 0.0;
  std::vector<int> meshesSeen(scene.meshes.size(), 0);
  for (int y = 0; y < size.y; ++y) {
    for (int x = 0; x < size.x; ++x) {
      const Ray ray = cameraRay(camera, size, x, y);
      const Hit hit = closestHit(tris, ray.origin, ray.direction);
      // Pixels whose centre lies within 0.05 px of an edge between surfaces are left to the rasteriser's
      // rules.
      const int mesh = hit.valid() ? tris[size_t(hit.triangle)].mesh : -1;
      bool nearEdge = false;
      for (auto [sx, sy] : {std::pair{0.45f, 0.5f}, {0.55f, 0.5f}, {0.5f, 0.45f}, {0.5f, 0.55f}}) {
        const Ray r = cameraRay(camera, size, x, y, sx, sy);
        const Hit h = closestHit(tris, r.origin, r.direction);
        if ((h.valid() ? tris[size_t(h.triangle)].mesh : -1) != mesh) nearEdge = true;
      }
      if (nearEdge) {
        ++edge;
        continue;
      }
      ++checked;
      const size_t i = size_t(y) * size.x + x;
      if (!hit.valid()) {
        EXPECT_EQ(albedo.at(x, y, 3), 0.0f) << x << "," << y;
        EXPECT_EQ(position[i * 4 + 3], 0.0f) << x << "," << y;
        EXPECT_EQ(depth.at(x, y, 0), 0.0f) << x << "," << y;
        EXPECT_EQ(glm::dvec3(rgb(normal, x, y)), glm::dvec3(0.0)) << x << "," << y;
        EXPECT_EQ(glm::dvec3(rgb(emission, x, y)), glm::dvec3(0.0)) << x << "," << y;
        continue;
      }
      ++covered;
      ++meshesSeen[size_t(mesh)];
      ASSERT_EQ(albedo.at(x, y, 3), 1.0f) << "pixel " << x << "," << y << " should be covered";
      ASSERT_EQ(position[i * 4 + 3], 1.0f) << x << "," << y;
      const glm::dvec3 o(ray.origin), d(ray.direction);
      const glm::dvec3 expectedP = o + d * hit.t;
      // Position from the view-depth layer (depth along the camera axis).
      const glm::dvec3 fromDepth = o + d * (double(depth.at(x, y, 0)) / glm::dot(d, forward));
      const glm::dvec3 fromPosition(position[i * 4], position[i * 4 + 1], position[i * 4 + 2]);
      const double posErr =
          std::max(glm::length(fromDepth - expectedP), glm::length(fromPosition - expectedP));
      maxPosErr = std::max(maxPosErr, posErr);
      EXPECT_LT(posErr, 1e-3) << x << "," << y;
      glm::dvec3 n = triangleNormal(tris[size_t(hit.triangle)]);
      if (glm::dot(n, o - expectedP) < 0.0) n = -n;
      const double nErr = glm::length(glm::dvec3(rgb(normal, x, y)) - n);
      maxNormalErr = std::max(maxNormalErr, nErr);
      EXPECT_LT(nErr, 1e-4) << x << "," << y;
      const Material& m = scene.materials[size_t(scene.meshes[size_t(mesh)].material)];
      for (int c = 0; c < 3; ++c) {
        const double ea = m.albedo[c], ee = m.emission[c];
        const double errA = std::abs(albedo.at(x, y, c) - ea), errE = std::abs(emission.at(x, y, c) - ee);
        maxAlbedoErr = std::max(maxAlbedoErr, errA / ea);
        EXPECT_LE(errA, ea * halfUlp + 1e-7) << x << "," << y << " albedo channel " << c;
        EXPECT_LE(errE, ee * halfUlp + 1e-7) << x << "," << y << " emission channel " << c;
      }
    }
  }
  for (size_t m = 0; m < meshesSeen.size(); ++m)
    EXPECT_GT(meshesSeen[m], 20) << "mesh " << m << " barely visible";
  EXPECT_GT(covered, checked / 3);
  EXPECT_LT(edge, size.x * size.y / 6);
  std::printf(
      "[ measure  ] gbuffer vs CPU: %d pixels checked (%d covered, %d edge pixels skipped); max position "
      "error %.3g m, max normal error %.3g, max albedo rel. error %.3g\n",
      checked, covered, edge, maxPosErr, maxNormalErr, maxAlbedoErr);
}

}  // namespace
}  // namespace ml::gputest
