// Emitter VPLs (engine/README.md, Formulas "Emitters"; passes/emitters/EmitterSampling.h) against closed forms: the
// fluxes add up to π Σ L_e A, each triangle gets its share of the VPLs, the VPL sum of a square emitter gives the
// closed-form irradiance below it, the emitting side, degenerate emitters; and render.samples' sub-pixel positions.
#include <gtest/gtest.h>

#include <cmath>
#include <map>

#include "passes/accumulate/Accumulator.h"
#include "passes/emitters/EmitterSampling.h"
#include "render/BuiltinProperties.h"
#include "scene/Shapes.h"

namespace ml {
namespace {

constexpr double kPi = 3.14159265358979323846;

// A w × h quad in the plane y = height facing down (−y), with the given radiance.
void addCeilingQuad(Scene& scene, glm::vec2 size, float height, glm::vec3 radiance, glm::vec3 offset = glm::vec3(0)) {
  Material m;
  m.name = "emitter" + std::to_string(scene.materials.size());
  m.albedo = glm::vec3(0.0f);
  m.emission = radiance;
  scene.materials.push_back(m);
  Mesh quad = makeQuad(size);
  // +z normal -> −y: rotate +90° about x.
  const glm::mat4 t = composeTransform(glm::vec3(0, height, 0) + offset, glm::vec3(1, 0, 0), 90.0f, glm::vec3(1));
  for (glm::vec3& p : quad.positions) p = glm::vec3(t * glm::vec4(p, 1.0f));
  for (glm::vec3& n : quad.normals) n = glm::normalize(glm::vec3(t * glm::vec4(n, 0.0f)));
  quad.material = int(scene.materials.size() - 1);
  scene.meshes.push_back(quad);
}

TEST(EmitterSampling, FluxesAddUpToTheEmittedFluxAndFollowPower) {
  Scene scene(builtinProperties());
  addCeilingQuad(scene, {1.0f, 0.5f}, 2.0f, {3.0f, 2.0f, 1.0f});
  addCeilingQuad(scene, {0.2f, 0.2f}, 2.0f, {20.0f, 20.0f, 20.0f}, {2, 0, 0});
  const std::vector<EmitterTriangle> emitters = collectEmitters(scene);
  ASSERT_EQ(emitters.size(), 4u);
  const glm::dvec3 expected = kPi * (glm::dvec3(3, 2, 1) * 0.5 + glm::dvec3(20) * 0.04);
  const glm::dvec3 total = emittedFlux(emitters);
  for (int k = 0; k < 3; ++k) EXPECT_NEAR(total[k], expected[k], 1e-6 * expected[k]);
  for (int n : {1, 7, 256, 4096}) {
    const std::vector<EmitterVpl> vpls = sampleEmitters(emitters, n, 1);
    ASSERT_EQ(int(vpls.size()), n);
    std::map<uint32_t, int> perTriangle;
    glm::dvec3 sum(0.0);
    for (const EmitterVpl& v : vpls) {
      sum += glm::dvec3(v.flux);
      ++perTriangle[v.triangle];
      EXPECT_NEAR(v.position.y, 2.0f, 1e-5f);
      EXPECT_NEAR(v.normal.y, -1.0f, 1e-6f) << "emits downwards, the side the quad faces";
    }
    if (n < 64) continue;  // a few VPLs cannot carry every colour's ratio
    for (int k = 0; k < 3; ++k) EXPECT_NEAR(sum[k] / expected[k], 1.0, 0.02) << n << " VPLs, channel " << k;
    // Stratified by power: each triangle gets N P_t VPLs to within one.
    double power = 0.0;
    for (const EmitterTriangle& e : emitters) power += e.power;
    for (size_t t = 0; t < emitters.size(); ++t)
      EXPECT_NEAR(perTriangle[uint32_t(t)], n * emitters[t].power / power, 1.01) << "triangle " << t;
  }
  // Luminance-weighted power: every VPL carries the same luminance.
  const std::vector<EmitterVpl> vpls = sampleEmitters(emitters, 512, 3);
  const auto lum = [](glm::vec3 c) { return 0.2126 * c.x + 0.7152 * c.y + 0.0722 * c.z; };
  for (const EmitterVpl& v : vpls) EXPECT_NEAR(lum(v.flux) / lum(vpls[0].flux), 1.0, 1e-4);
}

// Irradiance below the centre of a square emitter of half-side s at height h (radiance L): four corner rectangles,
// each E = L/2 [A/√(1+A²) atan(B/√(1+A²)) + B/√(1+B²) atan(A/√(1+B²))], A = B = s/h.
double squareIrradiance(double L, double s, double h) {
  const double a = s / h, r = std::sqrt(1.0 + a * a);
  return 4.0 * L / 2.0 * (2.0 * a / r * std::atan(a / r));
}

TEST(EmitterSampling, VplSumGivesTheClosedFormIrradianceOfASquare) {
  Scene scene(builtinProperties());
  const double L = 5.0, s = 0.5, h = 1.0;
  addCeilingQuad(scene, {2.0f * float(s), 2.0f * float(s)}, float(h), glm::vec3(float(L)));
  const std::vector<EmitterTriangle> emitters = collectEmitters(scene);
  for (uint32_t seed : {1u, 2u, 3u}) {
    const std::vector<EmitterVpl> vpls = sampleEmitters(emitters, 4096, seed);
    double e = 0.0;
    const glm::dvec3 x(0.0), nx(0.0, 1.0, 0.0);
    for (const EmitterVpl& v : vpls) {
      const glm::dvec3 d = glm::dvec3(v.position) - x;
      const double d2 = glm::dot(d, d);
      const glm::dvec3 w = d / std::sqrt(d2);
      e += double(v.flux.x) / kPi * std::max(0.0, glm::dot(nx, w)) * std::max(0.0, -glm::dot(glm::dvec3(v.normal), w)) / d2;
    }
    const double expected = squareIrradiance(L, s, h);
    EXPECT_NEAR(e / expected, 1.0, 2e-3) << "seed " << seed << ": " << e << " vs " << expected;
  }
}

TEST(EmitterSampling, DeterministicPerSeed) {
  Scene scene(builtinProperties());
  addCeilingQuad(scene, {1.0f, 1.0f}, 1.0f, glm::vec3(1.0f));
  const std::vector<EmitterTriangle> emitters = collectEmitters(scene);
  const std::vector<EmitterVpl> a = sampleEmitters(emitters, 100, 7), b = sampleEmitters(emitters, 100, 7),
                                c = sampleEmitters(emitters, 100, 8);
  ASSERT_EQ(a.size(), b.size());
  bool differ = false;
  for (size_t i = 0; i < a.size(); ++i) {
    EXPECT_EQ(a[i].position, b[i].position);
    differ = differ || a[i].position != c[i].position;
  }
  EXPECT_TRUE(differ) << "another seed rotates the pattern";
}

TEST(EmitterSampling, VertexNormalsDecideTheEmittingSide) {
  Scene scene(builtinProperties());
  addCeilingQuad(scene, {1.0f, 1.0f}, 1.0f, glm::vec3(1.0f));
  for (glm::vec3& n : scene.meshes[0].normals) n = -n;  // normals up, winding still facing down
  const std::vector<EmitterTriangle> emitters = collectEmitters(scene);
  ASSERT_FALSE(emitters.empty());
  for (const EmitterTriangle& e : emitters) EXPECT_NEAR(e.normal.y, 1.0f, 1e-6f);
}

TEST(EmitterSampling, DegenerateAndDarkEmittersSendNothing) {
  Scene scene(builtinProperties());
  addCeilingQuad(scene, {0.0f, 1.0f}, 1.0f, glm::vec3(1.0f));   // zero area
  addCeilingQuad(scene, {1.0f, 1.0f}, 1.0f, glm::vec3(0.0f));   // no emission
  EXPECT_TRUE(scene.hasEmission());
  const std::vector<EmitterTriangle> emitters = collectEmitters(scene);
  EXPECT_TRUE(emitters.empty());
  EXPECT_TRUE(sampleEmitters(emitters, 64, 1).empty());
  // Emission 1e6 on a tiny triangle: finite fluxes.
  Scene bright(builtinProperties());
  addCeilingQuad(bright, {1e-4f, 1e-4f}, 1.0f, glm::vec3(1e6f));
  for (const EmitterVpl& v : sampleEmitters(collectEmitters(bright), 64, 1))
    for (int k = 0; k < 3; ++k) EXPECT_TRUE(std::isfinite(v.flux[k]) && v.flux[k] > 0.0f);
}

TEST(RenderSamples, JitterIsCentredForOneSampleAndStratifiedForMany) {
  EXPECT_EQ(sampleJitter(0, 1, 5), glm::vec2(0.0f));
  for (int n : {4, 16, 64}) {
    std::vector<int> strata(size_t(n), 0);
    glm::dvec2 mean(0.0);
    for (int i = 0; i < n; ++i) {
      const glm::vec2 j = sampleJitter(i, n, 1);
      ASSERT_GE(j.x, -0.5f);
      ASSERT_LT(j.x, 0.5f);
      ASSERT_GE(j.y, -0.5f);
      ASSERT_LT(j.y, 0.5f);
      ++strata[size_t(std::min(n - 1, int((j.x + 0.5f) * float(n))))];
      mean += glm::dvec2(j);
    }
    for (int s : strata) EXPECT_EQ(s, 1) << n << " samples: one per column stratum";
    EXPECT_NEAR(mean.x / n, 0.0, 0.5 / n + 1e-6);
    EXPECT_NEAR(mean.y / n, 0.0, 0.1);
  }
}

}  // namespace
}  // namespace ml
