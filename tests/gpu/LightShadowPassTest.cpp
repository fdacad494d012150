// light_shadow pass vs CPU: each texel of each light's distance map holds the distance from the light to the
// nearest surface along the texel centre's ray through spotShadowFrame()'s projection.
#include <cstdio>

#include "GpuTestUtil.h"
#include "passes/common/SpotLightFrames.h"

namespace ml::gputest {
namespace {

class LightShadowPassGpu : public GpuTest {};

// A floor larger than both lights' frusta, and a box between the first light and the floor.
const char* kFloorScene = R"({
  "version": 1,
  "camera": {"position": [0, 2, 3], "target": [0, 0, 0], "up": [0, 1, 0], "fov_y_deg": 50},
  "materials": {"white": {"albedo": [0.8, 0.8, 0.8]}},
  "objects": [
    {"type": "quad", "name": "floor", "material": "white", "size": [8, 8],
     "transform": {"rotate_deg": [1, 0, 0, -90]}},
    {"type": "box", "name": "box", "material": "white", "size": [0.3, 0.2, 0.25],
     "transform": {"translate": [0.3, 0.35, 0.05], "rotate_deg": [0, 1, 0, 30]}}
  ],
  "lights": [
    {"type": "spot", "position": [0.2, 1.0, -0.1], "direction": [0.3, -1, 0.2], "intensity": [1, 1, 1],
     "cutoff_angle_deg": 30, "beam_width_deg": 20},
    {"type": "spot", "position": [-0.5, 1.6, 0.4], "target": [0, 0, 0], "intensity": [1, 1, 1],
     "cutoff_angle_deg": 45, "beam_width_deg": 10}
  ]
})";

constexpr float kNoOccluder = 1e30f;  // what the pass clears to (LightShadowPass.cpp)

TEST_F(LightShadowPassGpu, DistanceMapMatchesCpuRays) {
  const Scene scene = loadSceneText(kFloorScene);
  const int res = 64;
  Renderer renderer(scene, makeSettings(scene, {33, 33}, {"light_shadow.resolution=" + std::to_string(res)}));
  renderer.render(scene.camera, 0, 0.0);
  const gl::Texture& distance = renderer.resources().get("light_shadow.distance");
  ASSERT_EQ(distance.format(), gl::Format::R32F);
  ASSERT_EQ(distance.width(), res);
  ASSERT_EQ(distance.layers(), int(scene.lights.size()));
  const std::vector<Triangle> tris = sceneTriangles(scene);

  double maxRel = 0.0;
  int boxTexels = 0;
  for (size_t l = 0; l < scene.lights.size(); ++l) {
    const SpotLight& light = scene.lights[l];
    const SpotShadowFrame frame = spotShadowFrame(light, scene.bounds());
    const glm::dmat4 inverseVp = glm::inverse(glm::dmat4(frame.viewProjection));
    const glm::dvec3 origin(light.position);
    // The ray through texel (i, j) + (sx, sy), GL order (row 0 at the bottom, as the texture is read).
    auto texelHit = [&](int i, int j, double sx, double sy, glm::dvec3* dirOut) {
      const glm::dvec4 far =
          inverseVp * glm::dvec4((i + sx) / res * 2.0 - 1.0, (j + sy) / res * 2.0 - 1.0, 1.0, 1.0);
      const glm::dvec3 dir = glm::normalize(glm::dvec3(far) / far.w - origin);
      if (dirOut) *dirOut = dir;
      return closestHit(tris, origin, dir);
    };
    const std::vector<float> stored = distance.readFloats(int(l));
    int checked = 0, failures = 0;
    for (int j = 0; j < res; ++j) {
      for (int i = 0; i < res; ++i) {
        const Hit hit = texelHit(i, j, 0.5, 0.5, nullptr);
        const int mesh = hit.valid() ? tris[size_t(hit.triangle)].mesh : -1;
        bool nearEdge = false;
        for (auto [sx, sy] : {std::pair{0.45, 0.5}, {0.55, 0.5}, {0.5, 0.45}, {0.5, 0.55}}) {
          const Hit h = texelHit(i, j, sx, sy, nullptr);
          if ((h.valid() ? tris[size_t(h.triangle)].mesh : -1) != mesh) nearEdge = true;
        }
        if (nearEdge) continue;
        ++checked;
        const float got = stored[size_t(j) * res + i];
        if (!hit.valid()) {
          EXPECT_EQ(got, kNoOccluder) << "light " << l << " texel " << i << "," << j;
          continue;
        }
        if (mesh == 1) ++boxTexels;
        const double rel = relativeError(got, hit.t, 1e-12);
        maxRel = std::max(maxRel, rel);
        if (rel >= 1e-4 && ++failures <= 10)
          ADD_FAILURE() << "light " << l << " texel " << i << "," << j << ": GPU " << got << " m, CPU "
                        << hit.t << " m";
      }
    }
    EXPECT_EQ(failures, 0) << "light " << l;
    EXPECT_GT(checked, res * res * 9 / 10) << "light " << l;
  }
  EXPECT_GT(boxTexels, 30) << "the box should cover part of a distance map";
  std::printf("[ measure  ] light_shadow distance vs CPU: max rel. error %.3g (%d box texels)\n", maxRel,
              boxTexels);
}

}  // namespace
}  // namespace ml::gputest
