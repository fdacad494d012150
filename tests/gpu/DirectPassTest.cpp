// direct pass vs CPU: the closed form at one pixel, the falloff formula everywhere, and shadow-map visibility vs
// CPU ray casting (DESIGN.md §3, §6).
#include <cstdio>

#include "GpuTestUtil.h"
#include "scene/SpotFalloff.h"

namespace ml::gputest {
namespace {

class DirectPassGpu : public GpuTest {};

constexpr double kPi = 3.14159265358979323846;

struct GBufferSample {
  bool covered = false;
  glm::dvec3 position{0.0}, normal{0.0}, albedo{0.0};
};

// World position from the gbuffer.position resource, normal and albedo from the layers, per pixel (image order).
std::vector<GBufferSample> readGBuffer(const Renderer& renderer, const LayeredImage& img) {
  int nc = 0;
  const std::vector<float> position = readResourceTopDown(renderer, "gbuffer.position", &nc);
  EXPECT_EQ(nc, 4);
  const ImageLayer& normal = layer(img, "normal");
  const ImageLayer& albedo = layer(img, "albedo");
  std::vector<GBufferSample> out(size_t(img.width) * img.height);
  for (int y = 0; y < img.height; ++y) {
    for (int x = 0; x < img.width; ++x) {
      const size_t i = size_t(y) * img.width + x;
      GBufferSample& s = out[i];
      s.covered = position[i * 4 + 3] != 0.0f;
      s.position = {position[i * 4], position[i * 4 + 1], position[i * 4 + 2]};
      s.normal = glm::dvec3(rgb(normal, x, y));
      s.albedo = glm::dvec3(rgb(albedo, x, y));
    }
  }
  return out;
}

// L = albedo/π · I(ω) · max(0, n·wi) / d², summed over the lights, without visibility.
glm::dvec3 unshadowedDirect(const Scene& scene, const GBufferSample& s, int* rampLights = nullptr) {
  glm::dvec3 sum(0.0);
  for (const SpotLight& light : scene.lights) {
    const glm::dvec3 toLight = glm::dvec3(light.position) - s.position;
    const double d2 = glm::dot(toLight, toLight);
    if (!(d2 > 0.0)) continue;
    const glm::dvec3 wi = toLight / std::sqrt(d2);
    const double cosTheta = std::max(0.0, glm::dot(s.normal, wi));
    const glm::dvec3 intensity(spotIntensityTowards(light, glm::vec3(s.position)));
    if (rampLights && cosTheta > 0.0) {
      const double f = intensity.x / double(light.intensity.x);
      if (f > 0.0 && f < 1.0) ++*rampLights;
    }
    sum += s.albedo / kPi * intensity * cosTheta / d2;
  }
  return sum;
}

// The acceptance check: looking straight down at the floor's centre under the ceiling spot.
TEST_F(DirectPassGpu, DirectCentrePixelMatchesClosedForm) {
  const Scene scene = loadSceneFile(shippedScene("cornell_spot.json"));
  Renderer renderer(scene, makeSettings(scene, {65, 65}, {"light_shadow.resolution=256"}));
  const Camera camera = makeCamera({0.0f, 1.5f, 0.0f}, {0.0f, 0.0f, 0.0f}, {0.0f, 0.0f, -1.0f}, 10.0f);
  const LayeredImage img = renderLayers(renderer, camera, {"direct"});
  const glm::dvec3 albedo(0.725, 0.71, 0.68);
  const double intensity = 5.0, d = 1.98;
  const glm::dvec3 expected = albedo / kPi * intensity / (d * d);
  const glm::dvec3 got(rgb(layer(img, "direct"), 32, 32));
  double worst = 0.0;
  for (int c = 0; c < 3; ++c) {
    const double rel = relativeError(got[c], expected[c], 1e-12);
    worst = std::max(worst, rel);
    EXPECT_LT(rel, 1e-3) << "channel " << c << ": GPU " << got[c] << ", closed form " << expected[c];
  }
  std::printf("[ measure  ] direct centre pixel: GPU (%.6f %.6f %.6f), closed form (%.6f %.6f %.6f), "
              "max rel. error %.3g\n",
              got.x, got.y, got.z, expected.x, expected.y, expected.z, worst);
}

// Without shadows the direct layer is exactly the formula of DESIGN.md §3 on the G-buffer's own inputs,
// including the falloff ramp between beam width and cutoff (glsl/common/spot.glsl vs scene/SpotFalloff.h).
TEST_F(DirectPassGpu, DirectWithoutShadowsMatchesCpuEverywhere) {
  const Scene scene = loadSceneFile(shippedScene("cornell_spot.json"));
  Renderer renderer(scene, makeSettings(scene, {64, 64}, {"direct.shadows=false", "light_shadow.resolution=64"}));
  const LayeredImage img = renderLayers(renderer, scene.camera, {"direct", "normal", "albedo"});
  const std::vector<GBufferSample> gb = readGBuffer(renderer, img);
  const ImageLayer& direct = layer(img, "direct");
  int covered = 0, lit = 0, ramp = 0, failures = 0;
  double maxRel = 0.0, maxAbs = 0.0;
  for (int y = 0; y < img.height; ++y) {
    for (int x = 0; x < img.width; ++x) {
      const GBufferSample& s = gb[size_t(y) * img.width + x];
      const glm::dvec3 got(rgb(direct, x, y));
      if (!s.covered) {
        EXPECT_EQ(got, glm::dvec3(0.0)) << "uncovered pixel " << x << "," << y;
        continue;
      }
      ++covered;
      int rampLights = 0;
      const glm::dvec3 expected = unshadowedDirect(scene, s, &rampLights);
      if (expected.x > 0.0) ++lit;
      if (rampLights > 0) ++ramp;
      for (int c = 0; c < 3; ++c) {
        const double err = std::abs(got[c] - expected[c]);
        maxAbs = std::max(maxAbs, err);
        if (expected[c] > 1e-3) maxRel = std::max(maxRel, err / expected[c]);
        if (err > 1e-3 * std::abs(expected[c]) + 1e-6) {
          if (++failures <= 10)
            ADD_FAILURE() << "pixel " << x << "," << y << " channel " << c << ": GPU " << got[c] << ", CPU "
                          << expected[c];
        }
      }
    }
  }
  EXPECT_EQ(failures, 0);
  EXPECT_GT(covered, 64 * 64 * 9 / 10);
  EXPECT_GT(lit, covered / 4);
  EXPECT_GT(ramp, 50) << "too few pixels between beam width and cutoff to check the falloff ramp";
  std::printf("[ measure  ] direct (no shadows) vs CPU: %d covered, %d lit, %d in the falloff ramp; "
              "max rel. error %.3g (where > 1e-3), max abs. error %.3g\n",
              covered, lit, ramp, maxRel, maxAbs);
}

// With shadows: ~0 where a CPU ray from the surface to the light is blocked, ~the unshadowed value where not.
TEST_F(DirectPassGpu, DirectShadowsMatchCpuRayCasting) {
  const Scene scene = loadSceneFile(shippedScene("cornell_spot.json"));
  Renderer renderer(scene, makeSettings(scene, {64, 64}, {"direct.shadows=true", "light_shadow.resolution=512"}));
  const LayeredImage img = renderLayers(renderer, scene.camera, {"direct", "normal", "albedo"});
  const std::vector<GBufferSample> gb = readGBuffer(renderer, img);
  const ImageLayer& direct = layer(img, "direct");
  const std::vector<Triangle> tris = sceneTriangles(scene);
  ASSERT_EQ(scene.lights.size(), 1u);
  const glm::dvec3 lightPos(scene.lights[0].position);
  int litCone = 0, agree = 0, cpuShadowed = 0, cpuVisible = 0;
  for (int y = 0; y < img.height; ++y) {
    for (int x = 0; x < img.width; ++x) {
      const GBufferSample& s = gb[size_t(y) * img.width + x];
      if (!s.covered) continue;
      const glm::dvec3 unshadowed = unshadowedDirect(scene, s);
      if (!(unshadowed.x > 1e-6)) continue;
      ++litCone;
      const glm::dvec3 origin = s.position + s.normal * 1e-4;
      const glm::dvec3 toLight = lightPos - origin;
      const double dist = glm::length(toLight);
      const bool blocked = occluded(tris, origin, toLight / dist, 1e-5, dist - 1e-4);
      (blocked ? cpuShadowed : cpuVisible)++;
      const double ratio = double(direct.at(x, y, 0)) / unshadowed.x;
      const bool ok = blocked ? ratio < 0.02 : std::abs(ratio - 1.0) < 0.02;
      if (ok) ++agree;
    }
  }
  ASSERT_GT(litCone, 500);
  EXPECT_GT(cpuShadowed, litCone / 20) << "the scene should cast visible shadows";
  EXPECT_GT(cpuVisible, litCone / 2);
  const double agreement = double(agree) / double(litCone);
  EXPECT_GE(agreement, 0.97);
  std::printf("[ measure  ] shadows vs CPU ray casting: %d lit-cone pixels (%d occluded on the CPU), "
              "agreement %.2f%%\n",
              litCone, cpuShadowed, 100.0 * agreement);
}

}  // namespace
}  // namespace ml::gputest
