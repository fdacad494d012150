// Media VPLs by random walks on the CPU (passes/vpl_sample/MediaWalk.h; ../shared/DESIGN.md §3 "Media VPLs"):
// closed forms (an unbounded homogeneous medium, a furnace, first-collision probabilities through heterogeneous
// grids, the spot's direction density, the HG sampler), an independent reference walk (brute-force triangles,
// free flight by inverting the marched optical depth), determinism, the hard cases, and the speed on
// cornell_smoke (printed, not asserted).
#include <gtest/gtest.h>

#include <array>
#include <cmath>
#include <cstdio>
#include <functional>
#include <limits>
#include <random>

#include <glm/gtc/matrix_transform.hpp>

#include "SceneTestUtil.h"
#include "TestSupport.h"
#include "passes/common/MediaMath.h"
#include "passes/vpl_sample/MediaWalk.h"
#include "render/BuiltinProperties.h"
#include "scene/SceneLoader.h"
#include "scene/Shapes.h"
#include "scene/SpotFalloff.h"

namespace ml {
namespace {

using media::kPi;

double sum(const glm::dvec3& v) { return v.x + v.y + v.z; }
bool finite(const glm::vec3& v) { return std::isfinite(v.x) && std::isfinite(v.y) && std::isfinite(v.z); }
bool finite(const glm::dvec3& v) { return std::isfinite(v.x) && std::isfinite(v.y) && std::isfinite(v.z); }

// A medium over n interior voxels of `voxel` m (voxel (i, j, k) centred at origin + voxel·(i, j, k)), plus one
// voxel of zero padding on every side, as the VDB loader makes them.
Medium gridMedium(glm::ivec3 n, float voxel, glm::vec3 origin, float scale, glm::vec3 albedo, float g,
                  const std::function<float(int, int, int)>& density) {
  Medium m;
  m.name = "test";
  m.sigmaTScale = scale;
  m.albedo = albedo;
  m.g = g;
  DensityGrid& grid = m.grid;
  grid.size = n + 2;
  grid.indexOrigin = glm::ivec3(-1);
  grid.values.assign(size_t(grid.size.x) * grid.size.y * grid.size.z, 0.0f);
  for (int k = 0; k < n.z; ++k)
    for (int j = 0; j < n.y; ++j)
      for (int i = 0; i < n.x; ++i) {
        const float v = density(i, j, k);
        grid.values[(size_t(k + 1) * grid.size.y + (j + 1)) * grid.size.x + (i + 1)] = v;
        grid.maxValue = std::max(grid.maxValue, v);
        grid.activeVoxels += v != 0.0f ? 1 : 0;
      }
  grid.indexToWorld = glm::translate(glm::mat4(1.0f), origin) * glm::scale(glm::mat4(1.0f), glm::vec3(voxel));
  return m;
}

SpotLight isotropicLight(glm::vec3 position, glm::vec3 intensity) {
  SpotLight l;
  l.name = "iso";
  l.position = position;
  l.direction = {0.0f, -1.0f, 0.0f};
  l.intensity = intensity;
  l.cutoffAngleDeg = 180.0f;
  l.beamWidthDeg = 180.0f;
  return l;
}

// A beam of (numerically) one direction: cutoff 0.001°, spread 1.7e-5 m a metre away.
SpotLight narrowBeam(glm::vec3 position, glm::vec3 direction) {
  SpotLight l;
  l.name = "beam";
  l.position = position;
  l.direction = glm::normalize(direction);
  l.intensity = glm::vec3(1e6f);
  l.cutoffAngleDeg = 0.001f;
  l.beamWidthDeg = 0.0f;
  return l;
}

int addMaterial(Scene& s, glm::vec3 albedo) {
  Material m;
  m.name = "m" + std::to_string(s.materials.size());
  m.albedo = albedo;
  s.materials.push_back(m);
  return int(s.materials.size()) - 1;
}

// A closed room [lo, hi] of 6 quads facing inwards, one material per face (-x, +x, -y, +y, -z, +z).
void addRoom(Scene& s, glm::vec3 lo, glm::vec3 hi, const std::array<glm::vec3, 6>& albedos) {
  const glm::vec3 c = 0.5f * (lo + hi), e = hi - lo;
  struct Face {
    glm::vec3 axis;
    float deg;
    glm::vec3 at;
    glm::vec2 size;
  };
  const Face faces[6] = {
      {{0, 1, 0}, 90.0f, {lo.x, c.y, c.z}, {e.z, e.y}},   // -x wall, normal +x
      {{0, 1, 0}, -90.0f, {hi.x, c.y, c.z}, {e.z, e.y}},  // +x wall, normal -x
      {{1, 0, 0}, -90.0f, {c.x, lo.y, c.z}, {e.x, e.z}},  // floor, normal +y
      {{1, 0, 0}, 90.0f, {c.x, hi.y, c.z}, {e.x, e.z}},   // ceiling, normal -y
      {{0, 1, 0}, 0.0f, {c.x, c.y, lo.z}, {e.x, e.y}},    // back, normal +z
      {{0, 1, 0}, 180.0f, {c.x, c.y, hi.z}, {e.x, e.y}},  // front, normal -z
  };
  for (int f = 0; f < 6; ++f) {
    Mesh q = makeQuad(faces[f].size);
    transformMesh(q, composeTransform(faces[f].at, faces[f].axis, faces[f].deg, glm::vec3(1.0f)));
    q.name = "room/" + std::to_string(f);
    q.material = addMaterial(s, albedos[size_t(f)]);
    s.meshes.push_back(q);
  }
}

void expectAllFinite(const MediaWalkResult& r, int depth, const std::string& what) {
  for (const WalkVpl& v : r.vpls) {
    ASSERT_TRUE(finite(v.position) && finite(v.axis) && finite(v.flux)) << what;
    EXPECT_NEAR(glm::length(v.axis), 1.0f, 1e-4f) << what;
    EXPECT_GE(v.order, 1) << what;
    EXPECT_LE(v.order, depth) << what;
    EXPECT_GE(std::min({v.flux.x, v.flux.y, v.flux.z}), 0.0f) << what;
  }
  for (const auto& f : r.fluxByOrder) EXPECT_TRUE(finite(f)) << what;
  for (const auto& f : r.allFluxByOrder) EXPECT_TRUE(finite(f)) << what;
  EXPECT_TRUE(std::isfinite(r.seconds)) << what;
}

// ---- closed forms ------------------------------------------------------------------------------------------

TEST(MediaWalk, UnboundedHomogeneousMediumGivesPAlphaToTheKAndMeanFreePathOneOverSigmaT) {
  // σ_t = 10/m, constant over [-9, 9]³ m: a flight of 9 m has probability e^-90, so the medium is unbounded for
  // 8 flights of mean 0.1 m from the origin.
  Scene s(builtinProperties());
  const float sigma = 10.0f, alpha = 0.7f;
  s.media.push_back(gridMedium({10, 10, 10}, 2.0f, glm::vec3(-9.0f), sigma, glm::vec3(alpha), 0.5f,
                               [](int, int, int) { return 1.0f; }));
  s.lights.push_back(isotropicLight(glm::vec3(0.0f), {1.0f, 2.0f, 3.0f}));
  const glm::dvec3 power = glm::dvec3(spotTotalPower(s.lights[0]));
  ASSERT_NEAR(power.x, 4.0 * kPi, 1e-5);
  const MediaWalker walker(s);
  MediaWalkOptions o;
  o.walks = 10000;
  o.depth = 8;
  o.maxVpls = o.walks * o.depth;
  const MediaWalkResult r = walker.walk(o);
  EXPECT_EQ(r.walks, o.walks);
  ASSERT_EQ(r.vpls.size(), size_t(o.walks * o.depth)) << "every walk has depth medium vertices";
  ASSERT_EQ(r.fluxByOrder.size(), size_t(o.depth));
  for (int k = 1; k <= o.depth; ++k)
    for (int c = 0; c < 3; ++c)
      EXPECT_NEAR(r.fluxByOrder[size_t(k - 1)][c] / (power[c] * std::pow(double(alpha), k)), 1.0, 0.01)
          << "order " << k << " channel " << c;
  double mean = 0.0;
  int first = 0;
  for (const WalkVpl& v : r.vpls) {
    EXPECT_TRUE(v.medium);
    if (v.order != 1) continue;
    mean += glm::length(v.position);
    ++first;
  }
  ASSERT_EQ(first, o.walks);
  mean /= first;
  const double expected = 1.0 / sigma, sd = expected / std::sqrt(double(first));  // exponential: sd = mean
  EXPECT_NEAR(mean, expected, 3.0 * sd);
  expectAllFinite(r, o.depth, "unbounded");
}

TEST(MediaWalk, SpotDirectionsFollowTheFalloffAndCarryItsPower) {
  // Albedo 1 and a thin medium: each first vertex carries Φ = P/N and lies in the direction the walk started.
  Scene s(builtinProperties());
  s.media.push_back(gridMedium({10, 10, 10}, 2.0f, glm::vec3(-9.0f), 2.0f, glm::vec3(1.0f), 0.0f,
                               [](int, int, int) { return 1.0f; }));
  SpotLight l;
  l.position = glm::vec3(0.0f);
  l.direction = glm::normalize(glm::vec3(0.3f, -1.0f, 0.2f));
  l.intensity = {2.0f, 1.0f, 0.5f};
  l.cutoffAngleDeg = 35.0f;
  l.beamWidthDeg = 20.0f;
  s.lights.push_back(l);
  const MediaWalker walker(s);
  MediaWalkOptions o;
  o.walks = 20000;
  o.depth = 1;
  o.maxVpls = o.walks;
  const MediaWalkResult r = walker.walk(o);
  ASSERT_EQ(r.vpls.size(), size_t(o.walks));
  const glm::dvec3 power(spotTotalPower(l));
  for (int c = 0; c < 3; ++c) EXPECT_NEAR(r.fluxByOrder[0][c] / power[c], 1.0, 1e-4);
  // Histogram of θ against f(θ) sin θ / ∫ f sin.
  const int bins = 35;
  std::vector<double> hist(bins, 0.0);
  const double cutoff = glm::radians(35.0), beam = glm::radians(20.0);
  for (const WalkVpl& v : r.vpls) {
    const double c = glm::dot(glm::dvec3(glm::normalize(v.position)), glm::dvec3(l.direction));
    const double theta = std::acos(std::clamp(c, -1.0, 1.0));
    ASSERT_LE(theta, cutoff + 1e-4);
    hist[size_t(std::min(bins - 1, int(theta / cutoff * bins)))] += 1.0 / o.walks;
  }
  std::vector<double> expected(bins, 0.0);
  double norm = 0.0;
  for (int b = 0; b < bins; ++b) {
    const int sub = 200;
    for (int i = 0; i < sub; ++i) {
      const double t = (b + (i + 0.5) / sub) * cutoff / bins;
      expected[size_t(b)] += spotFalloff(float(std::cos(t)), float(beam), float(cutoff)) * std::sin(t) * cutoff / bins / sub;
    }
    norm += expected[size_t(b)];
  }
  for (int b = 0; b < bins; ++b) {
    const double e = expected[size_t(b)] / norm;
    // Stratified directions: far below the binomial sd; allow 3 binomial sd plus the bins' float edges.
    EXPECT_NEAR(hist[size_t(b)], e, 3.0 * std::sqrt(e * (1.0 - e) / o.walks) + 2e-4) << "bin " << b;
  }
}

TEST(MediaWalk, FurnaceKeepsEveryOrderAtThePower) {
  // A closed box of albedo 1 filled with a heterogeneous medium of albedo 1: nothing is absorbed or escapes.
  Scene s(builtinProperties());
  addRoom(s, glm::vec3(-1.0f), glm::vec3(1.0f), {glm::vec3(1.0f), glm::vec3(1.0f), glm::vec3(1.0f), glm::vec3(1.0f),
                                                glm::vec3(1.0f), glm::vec3(1.0f)});
  s.media.push_back(gridMedium({10, 10, 10}, 0.2f, glm::vec3(-0.9f), 2.0f, glm::vec3(1.0f), 0.3f,
                               [](int i, int j, int k) { return 0.2f + 0.8f * float((i * 7 + j * 3 + k * 5) % 10) / 9.0f; }));
  s.lights.push_back(isotropicLight({0.1f, -0.2f, 0.3f}, {1.0f, 1.0f, 1.0f}));
  const MediaWalker walker(s);
  MediaWalkOptions o;
  o.walks = 4000;
  o.depth = 8;
  o.maxVpls = o.walks * o.depth;
  o.skipSurfacePrefix = false;
  const MediaWalkResult r = walker.walk(o);
  const double power = 4.0 * kPi;
  for (int k = 0; k < o.depth; ++k) {
    for (int c = 0; c < 3; ++c) EXPECT_NEAR(r.allFluxByOrder[size_t(k)][c] / power, 1.0, 0.01) << "order " << k + 1;
    std::printf("furnace order %d: %.7f of P\n", k + 1, r.allFluxByOrder[size_t(k)].x / power);
  }
  int medium = 0;
  for (const WalkVpl& v : r.vpls) medium += v.medium ? 1 : 0;
  EXPECT_GT(medium, int(r.vpls.size()) / 10) << "both kinds of vertex";
  EXPECT_LT(medium, int(r.vpls.size()) * 9 / 10) << "both kinds of vertex";
  for (const WalkVpl& v : r.vpls) ASSERT_LE(std::max({std::abs(v.position.x), std::abs(v.position.y), std::abs(v.position.z)}), 1.0f + 1e-4f) << "inside the box";
  expectAllFinite(r, o.depth, "furnace");
}

// The fraction of walks of a narrow beam whose first vertex is a medium collision, against 1 − T along the beam.
void expectFirstCollisionProbability(const Medium& m, glm::vec3 from, glm::vec3 dir, const std::string& what) {
  Scene s(builtinProperties());
  s.media.push_back(m);
  s.lights.push_back(narrowBeam(from, dir));
  const MediaWalker walker(s);
  MediaWalkOptions o;
  o.walks = 20000;
  o.depth = 1;
  o.maxVpls = o.walks;
  const MediaWalkResult r = walker.walk(o);
  const glm::mat4 toWorld = glm::inverse(m.grid.worldToUvw());
  const glm::vec3 lo(toWorld * glm::vec4(0, 0, 0, 1)), hi(toWorld * glm::vec4(1, 1, 1, 1));
  for (const WalkVpl& v : r.vpls) {
    ASSERT_TRUE(v.medium) << what;
    ASSERT_TRUE(glm::all(glm::greaterThanEqual(v.position, lo - 1e-4f)) && glm::all(glm::lessThanEqual(v.position, hi + 1e-4f)))
        << what << ": a collision outside the grid's box";
  }
  const double p = double(r.vpls.size()) / o.walks;
  const glm::dvec3 a(from), b = glm::dvec3(from) + 10.0 * glm::dvec3(glm::normalize(dir));
  const double expected = 1.0 - media::transmittance(m, a, b, 200000);
  const double sd = std::sqrt(expected * (1.0 - expected) / o.walks);
  EXPECT_GT(expected, 0.2) << what;
  EXPECT_LT(expected, 0.8) << what;
  EXPECT_NEAR(p, expected, 3.0 * sd) << what << " (optical depth " << -std::log(1.0 - expected) << ")";
}

TEST(MediaWalk, DeltaTrackingFirstCollisionMatchesOneMinusTransmittance) {
  // A slab whose density ramps linearly along the beam (x), at normal incidence through voxel centres in y, z.
  const Medium ramp = gridMedium({20, 3, 3}, 0.05f, glm::vec3(0.0f), 1.4f, glm::vec3(0.8f), 0.0f,
                                 [](int i, int, int) { return float(i + 1) / 20.0f; });
  expectFirstCollisionProbability(ramp, {-0.5f, 0.05f, 0.05f}, {1.0f, 0.0f, 0.0f}, "ramp");
  // Closed form of the ramp: trilinear is linear between centres (and to the zero padding at both ends), so
  // ∫ = voxel · Σ values exactly; 1.4 · 0.05 · Σ (i + 1)/20 = 1.4 · 0.05 · 10.5.
  const double tau = -std::log(media::transmittance(ramp, {-0.5, 0.05, 0.05}, {9.5, 0.05, 0.05}, 200000));
  EXPECT_NEAR(tau, 1.4 * 0.05 * 10.5, 1e-4);
  // A checkerboard-ish grid, crossed obliquely.
  const Medium checker = gridMedium({12, 12, 12}, 0.08f, glm::vec3(0.0f), 1.2f, glm::vec3(0.8f), 0.0f,
                                    [](int i, int j, int k) { return ((i + j + k) % 2) ? 1.0f : 0.1f + 0.05f * float(i % 3); });
  expectFirstCollisionProbability(checker, {-0.3f, 0.1f, 0.2f}, {1.0f, 0.45f, 0.3f}, "checkerboard");
}

// ---- an independent reference walk -------------------------------------------------------------------------

struct RefTriangle {
  glm::dvec3 a, e1, e2, n;
  glm::dvec3 albedo;
};

// The same model as MediaWalker, written differently: brute-force Möller–Trumbore triangles, free flight by
// marching the optical depth (midpoint rule, step h) until it reaches −log(1 − u), stratified light directions
// uniform in the cone weighted by I f(θ) · 2π(1 − cos c), std::mt19937_64.
struct ReferenceWalk {
  std::vector<RefTriangle> tris;
  const Medium* medium = nullptr;
  glm::dvec3 boxLo{0.0}, boxHi{0.0};
  double h = 0.01;

  explicit ReferenceWalk(const Scene& s) {
    for (const Mesh& m : s.meshes)
      for (size_t t = 0; t < m.indices.size(); t += 3) {
        RefTriangle r;
        r.a = m.positions[m.indices[t]];
        r.e1 = glm::dvec3(m.positions[m.indices[t + 1]]) - r.a;
        r.e2 = glm::dvec3(m.positions[m.indices[t + 2]]) - r.a;
        r.n = glm::normalize(glm::cross(r.e1, r.e2));
        r.albedo = glm::dvec3(s.materials[size_t(m.material)].albedo);
        tris.push_back(r);
      }
    if (!s.media.empty()) {
      medium = &s.media[0];
      const glm::dmat4 toWorld = glm::inverse(glm::dmat4(medium->grid.worldToUvw()));
      boxLo = glm::dvec3(toWorld * glm::dvec4(0, 0, 0, 1));
      boxHi = glm::dvec3(toWorld * glm::dvec4(1, 1, 1, 1));
    }
  }

  double nearest(const glm::dvec3& o, const glm::dvec3& d, const RefTriangle** hit) const {
    double best = std::numeric_limits<double>::infinity();
    for (const RefTriangle& t : tris) {
      const glm::dvec3 p = glm::cross(d, t.e2);
      const double det = glm::dot(t.e1, p);
      if (std::abs(det) < 1e-14) continue;
      const glm::dvec3 s = o - t.a;
      const double u = glm::dot(s, p) / det;
      if (u < 0.0 || u > 1.0) continue;
      const glm::dvec3 q = glm::cross(s, t.e1);
      const double v = glm::dot(d, q) / det;
      if (v < 0.0 || u + v > 1.0) continue;
      const double dist = glm::dot(t.e2, q) / det;
      if (dist > 1e-7 && dist < best) {
        best = dist;
        *hit = &t;
      }
    }
    return best;
  }

  // Distance of the collision before tEnd, or +inf.
  double flight(const glm::dvec3& o, const glm::dvec3& d, double tEnd, std::mt19937_64& rng) const {
    if (!medium) return std::numeric_limits<double>::infinity();
    std::uniform_real_distribution<double> uni(0.0, 1.0);
    double t0 = 0.0, t1 = tEnd;
    for (int a = 0; a < 3; ++a) {
      if (d[a] == 0.0) continue;
      double ta = (boxLo[a] - o[a]) / d[a], tb = (boxHi[a] - o[a]) / d[a];
      if (ta > tb) std::swap(ta, tb);
      t0 = std::max(t0, ta);
      t1 = std::min(t1, tb);
    }
    const double target = -std::log(1.0 - uni(rng));
    double tau = 0.0;
    for (double t = t0; t < t1; t += h) {
      const double step = std::min(h, t1 - t);
      const double sigma = media::sigmaT(*medium, o + (t + 0.5 * step) * d);
      if (tau + sigma * step >= target) return t + (target - tau) / sigma;
      tau += sigma * step;
    }
    return std::numeric_limits<double>::infinity();
  }

  static glm::dvec3 around(const glm::dvec3& n, double cosTheta, double phi) {
    const glm::dvec3 helper = std::abs(n.x) < 0.6 ? glm::dvec3(1, 0, 0) : glm::dvec3(0, 1, 0);
    const glm::dvec3 t = glm::normalize(glm::cross(helper, n)), b = glm::cross(n, t);
    const double sinTheta = std::sqrt(std::max(0.0, 1.0 - cosTheta * cosTheta));
    return glm::normalize(cosTheta * n + sinTheta * (std::cos(phi) * t + std::sin(phi) * b));
  }

  // Sums of every vertex's flux and of the recorded ones (skipSurfacePrefix) by order.
  void run(const SpotLight& light, int walks, int depth, uint64_t seed, std::vector<glm::dvec3>& all,
           std::vector<glm::dvec3>& recorded) const {
    all.assign(size_t(depth), glm::dvec3(0.0));
    recorded.assign(size_t(depth), glm::dvec3(0.0));
    std::mt19937_64 rng(seed);
    std::uniform_real_distribution<double> uni(0.0, 1.0);
    const double cosCut = std::cos(glm::radians(double(light.cutoffAngleDeg)));
    const double beam = glm::radians(double(light.beamWidthDeg)), cut = glm::radians(double(light.cutoffAngleDeg));
    const glm::dvec3 albedo(medium ? medium->albedo : glm::vec3(0.0f));
    const double g = medium ? medium->g : 0.0;
    for (int w = 0; w < walks; ++w) {
      const double cosTheta = 1.0 - (1.0 - cosCut) * (w + uni(rng)) / walks;
      glm::dvec3 dir = around(glm::dvec3(light.direction), cosTheta, 2.0 * kPi * uni(rng));
      glm::dvec3 flux = glm::dvec3(light.intensity) * double(spotFalloff(float(cosTheta), float(beam), float(cut))) *
                        (2.0 * kPi * (1.0 - cosCut)) / double(walks);
      glm::dvec3 o(light.position);
      bool hadMedium = false;
      for (int k = 1; k <= depth; ++k) {
        const RefTriangle* hit = nullptr;
        const double ts = nearest(o, dir, &hit);
        const double tm = flight(o, dir, ts, rng);
        if (tm < ts) {
          o += tm * dir;
          flux *= albedo;
          hadMedium = true;
          dir = around(dir, sampleHgCosTheta(g, uni(rng)), 2.0 * kPi * uni(rng));
        } else if (hit) {
          o += ts * dir;
          flux *= hit->albedo;
          const glm::dvec3 n = glm::dot(hit->n, dir) > 0.0 ? -hit->n : hit->n;
          dir = around(n, std::sqrt(uni(rng)), 2.0 * kPi * uni(rng));
        } else {
          break;
        }
        all[size_t(k - 1)] += flux;
        if (hadMedium) recorded[size_t(k - 1)] += flux;
      }
    }
  }
};

TEST(MediaWalk, AgreesWithAnIndependentReferenceWalkInABoxRoom) {
  Scene s(builtinProperties());
  addRoom(s, {-1.0f, 0.0f, -1.0f}, {1.0f, 2.0f, 1.0f},
          {glm::vec3(0.75f, 0.6f, 0.55f), glm::vec3(0.55f, 0.75f, 0.6f), glm::vec3(0.7f), glm::vec3(0.8f),
           glm::vec3(0.7f, 0.7f, 0.75f), glm::vec3(0.65f)});
  s.media.push_back(gridMedium({8, 8, 8}, 0.15f, {-0.55f, 0.35f, -0.5f}, 2.5f, {0.9f, 0.8f, 0.85f}, 0.3f,
                               [](int i, int j, int k) {
                                 return 0.3f + 0.7f * float((i * 5 + j * 11 + k * 3) % 8) / 7.0f;
                               }));
  SpotLight l;
  l.position = {0.1f, 1.9f, 0.05f};
  l.direction = glm::normalize(glm::vec3(0.1f, -1.0f, -0.05f));
  l.intensity = {5.0f, 4.0f, 3.0f};
  l.cutoffAngleDeg = 35.0f;
  l.beamWidthDeg = 25.0f;
  s.lights.push_back(l);
  const int walks = 100000, depth = 8;  // the two estimates differ by about 0.25 % (one sd) at order 8
  const MediaWalker walker(s);
  MediaWalkOptions o;
  o.walks = walks;
  o.depth = depth;
  o.maxVpls = walks * depth;
  o.seed = 7;
  const MediaWalkResult r = walker.walk(o);
  expectAllFinite(r, depth, "room");
  std::vector<glm::dvec3> all, recorded;
  ReferenceWalk(s).run(l, walks, depth, 12345, all, recorded);
  for (int k = 0; k < depth; ++k) {
    EXPECT_NEAR(sum(r.allFluxByOrder[size_t(k)]) / sum(all[size_t(k)]), 1.0, 0.01) << "all, order " << k + 1;
    EXPECT_NEAR(sum(r.fluxByOrder[size_t(k)]) / sum(recorded[size_t(k)]), 1.0, 0.01) << "recorded, order " << k + 1;
    std::printf("order %d: all %.5f / ref %.5f, recorded %.5f / ref %.5f\n", k + 1, sum(r.allFluxByOrder[size_t(k)]),
                sum(all[size_t(k)]), sum(r.fluxByOrder[size_t(k)]), sum(recorded[size_t(k)]));
  }
  EXPECT_GT(sum(recorded[0]), 0.1 * sum(all[0])) << "the beam reaches the medium";
}

// ---- determinism, the HG sampler, ray casting ---------------------------------------------------------------

bool sameVpls(const MediaWalkResult& a, const MediaWalkResult& b) {
  if (a.vpls.size() != b.vpls.size() || a.walks != b.walks) return false;
  for (size_t i = 0; i < a.vpls.size(); ++i) {
    const WalkVpl &x = a.vpls[i], &y = b.vpls[i];
    if (x.position != y.position || x.axis != y.axis || x.flux != y.flux || x.order != y.order || x.medium != y.medium)
      return false;
  }
  return true;
}

Scene smokeRoom() {
  Scene s(builtinProperties());
  addRoom(s, {-1.0f, 0.0f, -1.0f}, {1.0f, 2.0f, 1.0f},
          {glm::vec3(0.63f, 0.065f, 0.05f), glm::vec3(0.14f, 0.45f, 0.091f), glm::vec3(0.725f), glm::vec3(0.725f),
           glm::vec3(0.725f), glm::vec3(0.725f)});
  s.media.push_back(gridMedium({8, 8, 8}, 0.15f, {-0.5f, 0.4f, -0.5f}, 3.0f, glm::vec3(0.8f), 0.3f,
                               [](int i, int j, int k) { return float((i + 2 * j + 3 * k) % 5) / 4.0f; }));
  SpotLight l;
  l.position = {0.0f, 1.98f, 0.0f};
  l.intensity = glm::vec3(5.0f);
  l.cutoffAngleDeg = 35.0f;
  l.beamWidthDeg = 25.0f;
  s.lights.push_back(l);
  return s;
}

TEST(MediaWalk, SameSeedIsBitIdenticalAndAnotherSeedDiffers) {
  const Scene s = smokeRoom();
  const MediaWalker a(s), b(s);
  MediaWalkOptions o;
  o.maxVpls = 512;
  const MediaWalkResult r1 = a.walk(o), r2 = a.walk(o), r3 = b.walk(o);
  ASSERT_GT(r1.vpls.size(), 400u);
  EXPECT_LE(r1.vpls.size(), 512u);
  EXPECT_GT(r1.walks, 0);
  EXPECT_TRUE(sameVpls(r1, r2));
  EXPECT_TRUE(sameVpls(r1, r3)) << "a second walker on the same scene";
  o.seed = 2;
  EXPECT_FALSE(sameVpls(r1, a.walk(o)));
  expectAllFinite(r1, o.depth, "smoke room");
  // Walk count: the next walk would not have fit, and the flux is per walk completed.
  o.seed = 1;
  o.walks = r1.walks;
  o.maxVpls = 1 << 20;
  const MediaWalkResult exact = a.walk(o);
  EXPECT_TRUE(sameVpls(r1, exact)) << "walks = 0 is the same as running its count of walks";
  o.walks = r1.walks + 1;
  EXPECT_GT(a.walk(o).vpls.size(), 512u) << "one walk more would exceed maxVpls";
}

TEST(MediaWalk, MovingTheLightKeepsEachWalksStart) {
  // Temporal coherence: walk j starts with the same light-space direction when the light moves.
  Scene s(builtinProperties());
  s.media.push_back(gridMedium({10, 10, 10}, 2.0f, glm::vec3(-9.0f), 0.01f, glm::vec3(1.0f), 0.0f,
                               [](int, int, int) { return 1.0f; }));
  s.lights.push_back(isotropicLight(glm::vec3(0.0f), glm::vec3(1.0f)));
  const MediaWalker walker(s);
  MediaWalkOptions o;
  o.walks = 64;
  o.depth = 1;
  o.maxVpls = 64;
  s.media[0].sigmaTScale = 1e3f;  // read at walk(): the first collision lies ~1 mm along the start direction
  const MediaWalkResult r1 = walker.walk(o);
  s.lights[0].position = {0.5f, -0.25f, 0.125f};
  const MediaWalkResult r2 = walker.walk(o);
  ASSERT_EQ(r1.vpls.size(), r2.vpls.size());
  for (size_t i = 0; i < r1.vpls.size(); ++i) {
    const glm::vec3 d1 = glm::normalize(r1.vpls[i].position), d2 = glm::normalize(r2.vpls[i].position - s.lights[0].position);
    EXPECT_GT(glm::dot(d1, d2), 0.9999f) << "walk " << i;
  }
}

TEST(MediaWalk, HenyeyGreensteinSamplerMatchesThePhaseFunction) {
  std::mt19937_64 rng(3);
  std::uniform_real_distribution<double> uni(0.0, 1.0);
  for (double g : {-0.9, 0.0, 0.3, 0.9}) {
    const int n = 200000, bins = 40;
    std::vector<double> hist(bins, 0.0);
    double meanCos = 0.0;
    for (int i = 0; i < n; ++i) {
      const double mu = sampleHgCosTheta(g, uni(rng));
      ASSERT_TRUE(mu >= -1.0 && mu <= 1.0);
      hist[size_t(std::min(bins - 1, int((mu + 1.0) * 0.5 * bins)))] += 1.0 / n;
      meanCos += mu / n;
    }
    for (int b = 0; b < bins; ++b) {
      double e = 0.0;
      const int sub = 400;
      for (int i = 0; i < sub; ++i) {
        const double mu = -1.0 + (b + (i + 0.5) / sub) * 2.0 / bins;
        e += 2.0 * kPi * media::hgPhase(mu, g) * 2.0 / bins / sub;
      }
      EXPECT_NEAR(hist[size_t(b)], e, 4.0 * std::sqrt(e * (1.0 - e) / n) + 1e-6) << "g " << g << " bin " << b;
    }
    EXPECT_NEAR(meanCos, g, 0.01) << "g " << g;
    // Directions: unit, about the given axis.
    const glm::vec3 axis = glm::normalize(glm::vec3(0.2f, -0.7f, 0.4f));
    double dirCos = 0.0;
    for (int i = 0; i < 20000; ++i) {
      const glm::vec3 d = sampleHgDirection(axis, g, uni(rng), uni(rng));
      ASSERT_NEAR(glm::length(d), 1.0f, 1e-5f);
      dirCos += glm::dot(d, axis) / 20000.0;
    }
    EXPECT_NEAR(dirCos, g, 0.02) << "g " << g;
  }
  // Limits and clamps: finite, in range.
  for (double g : {-1.0, -0.999999, 1.0, 2.0, -5.0, 1e-5, std::nan("")})
    for (double u : {0.0, 0.5, 1.0 - 1e-16}) {
      const double mu = sampleHgCosTheta(g, u);
      EXPECT_TRUE(mu >= -1.0 && mu <= 1.0) << g << " " << u;
    }
  EXPECT_EQ(sampleHgCosTheta(1.0, 0.3), 1.0);
  EXPECT_EQ(sampleHgCosTheta(-1.0, 0.3), -1.0);
  EXPECT_TRUE(finite(sampleHgDirection(glm::vec3(0.0f), 0.5, 0.3, 0.7))) << "a zero direction";
}

TEST(MediaWalk, IntersectFindsAKnownQuad) {
  Scene s(builtinProperties());
  s.materials.push_back(Material{});
  Mesh q = makeQuad({2.0f, 2.0f});  // z = 0, x, y in [-1, 1]
  s.meshes.push_back(q);
  const MediaWalker w(s);
  constexpr float kInf = std::numeric_limits<float>::infinity();
  EXPECT_NEAR(w.intersect({0.2f, 0.3f, 1.0f}, {0.0f, 0.0f, -1.0f}, 0.0f, kInf), 1.0f, 1e-6f);
  EXPECT_NEAR(w.intersect({0.2f, 0.3f, -2.0f}, {0.0f, 0.0f, 1.0f}, 0.0f, kInf), 2.0f, 1e-6f) << "from behind";
  EXPECT_NEAR(w.intersect({0.2f, 0.3f, 1.0f}, {0.0f, 0.0f, -2.0f}, 0.0f, kInf), 0.5f, 1e-6f) << "t in units of d";
  const glm::vec3 d = glm::normalize(glm::vec3(0.5f, 0.0f, -1.0f));
  EXPECT_NEAR(w.intersect({0.0f, 0.0f, 1.0f}, d, 0.0f, kInf), std::sqrt(1.25f), 1e-5f) << "oblique";
  EXPECT_EQ(w.intersect({1.5f, 0.0f, 1.0f}, {0.0f, 0.0f, -1.0f}, 0.0f, kInf), kInf) << "beside the quad";
  EXPECT_EQ(w.intersect({0.2f, 0.3f, 1.0f}, {0.0f, 0.0f, 1.0f}, 0.0f, kInf), kInf) << "away from it";
  EXPECT_EQ(w.intersect({0.2f, 0.3f, 1.0f}, {0.0f, 0.0f, -1.0f}, 0.0f, 0.9f), kInf) << "beyond tMax";
  EXPECT_EQ(w.intersect({0.2f, 0.3f, 1.0f}, {0.0f, 0.0f, -1.0f}, 1.1f, kInf), kInf) << "before tMin";
  EXPECT_EQ(w.intersect({0.2f, 0.3f, 1.0f}, {0.0f, 0.0f, 0.0f}, 0.0f, kInf), kInf) << "zero direction";
  const Scene nothing(builtinProperties());
  const MediaWalker empty(nothing);
  EXPECT_EQ(empty.intersect({0.0f, 0.0f, 1.0f}, {0.0f, 0.0f, -1.0f}, 0.0f, kInf), kInf) << "no triangles";
}

// ---- hard cases ----------------------------------------------------------------------------------------------

TEST(MediaWalk, HardCasesStayFiniteAndTerminate) {
  struct Case {
    std::string name;
    std::function<void(Scene&)> edit;
  };
  const std::vector<Case> cases = {
      {"smoke room", [](Scene&) {}},
      {"density 0", [](Scene& s) { std::fill(s.media[0].grid.values.begin(), s.media[0].grid.values.end(), 0.0f); }},
      {"sigma_t scale 0", [](Scene& s) { s.media[0].sigmaTScale = 0.0f; }},
      {"no medium", [](Scene& s) { s.media.clear(); }},
      {"sigma_t 1e4", [](Scene& s) {
         for (float& v : s.media[0].grid.values) v = 1.0f;
         s.media[0].sigmaTScale = 1e4f;
       }},
      {"g 0.9", [](Scene& s) { s.media[0].g = 0.9f; }},
      {"g -0.9", [](Scene& s) { s.media[0].g = -0.9f; }},
      {"g 1", [](Scene& s) { s.media[0].g = 1.0f; }},
      {"g -1", [](Scene& s) { s.media[0].g = -1.0f; }},
      {"medium albedo 0", [](Scene& s) { s.media[0].albedo = glm::vec3(0.0f); }},
      {"medium albedo 1", [](Scene& s) { s.media[0].albedo = glm::vec3(1.0f); }},
      {"surface albedo 0", [](Scene& s) { for (Material& m : s.materials) m.albedo = glm::vec3(0.0f); }},
      {"all albedo 1", [](Scene& s) {
         for (Material& m : s.materials) m.albedo = glm::vec3(1.0f);
         s.media[0].albedo = glm::vec3(1.0f);
       }},
      {"no lights", [](Scene& s) { s.lights.clear(); }},
      {"zero light direction", [](Scene& s) { s.lights[0].direction = glm::vec3(0.0f); }},
      {"zero intensity", [](Scene& s) { s.lights[0].intensity = glm::vec3(0.0f); }},
      {"cutoff 0", [](Scene& s) { s.lights[0].cutoffAngleDeg = 0.0f; s.lights[0].beamWidthDeg = 0.0f; }},
      {"no triangles", [](Scene& s) { s.meshes.clear(); }},
      {"empty scene", [](Scene& s) { s.meshes.clear(); s.media.clear(); s.lights.clear(); }},
      {"light outside", [](Scene& s) { s.lights[0].position = {0.0f, 5.0f, 0.0f}; }},
  };
  for (const Case& c : cases) {
    Scene s = smokeRoom();
    c.edit(s);
    const MediaWalker walker(s);
    for (bool skip : {true, false})
      for (int walks : {0, 300}) {
        MediaWalkOptions o;
        o.maxVpls = 256;
        o.depth = 8;
        o.walks = walks;
        o.skipSurfacePrefix = skip;
        const MediaWalkResult r = walker.walk(o);
        const std::string what = c.name + (skip ? " skip" : " all") + " walks " + std::to_string(walks);
        expectAllFinite(r, o.depth, what);
        EXPECT_LE(r.vpls.size(), 256u) << what;
        EXPECT_GE(r.walks, 0) << what;
        EXPECT_LE(r.walks, 64 * 256) << what;
        if (walks > 0) {
          EXPECT_EQ(r.walks, walks) << what;
        }
        if (c.name == "no lights" || c.name == "empty scene" || c.name == "zero intensity" || c.name == "cutoff 0") {
          EXPECT_TRUE(r.vpls.empty()) << what;
          if (walks == 0) {
            EXPECT_EQ(r.walks, 0) << what;
          }
        }
        if (c.name == "sigma_t 1e4") {
          // Mean free path 0.1 mm: every walk that enters the box collides depth times there.
          int full = 0;
          for (const WalkVpl& v : r.vpls) full += (v.order == o.depth && v.medium) ? 1 : 0;
          EXPECT_GT(full, 0) << what;
        }
        if (c.name == "medium albedo 0" && skip) {
          EXPECT_TRUE(r.vpls.empty()) << what << ": zero-flux vertices end the walk unrecorded";
        }
      }
  }
}

TEST(MediaWalk, SkipSurfacePrefixRecordsOnlyPathsThatMetTheMedium) {
  Scene s = smokeRoom();
  s.media.clear();
  s.lights[0].cutoffAngleDeg = 25.0f;  // the whole cone lands on the floor (radius 1.98 tan 25° = 0.92 m)
  s.lights[0].beamWidthDeg = 20.0f;
  const MediaWalker walker(s);
  MediaWalkOptions o;
  o.walks = 500;
  o.depth = 4;
  o.maxVpls = 1 << 20;
  o.skipSurfacePrefix = true;
  const MediaWalkResult skipped = walker.walk(o);
  EXPECT_TRUE(skipped.vpls.empty());
  EXPECT_GT(sum(skipped.allFluxByOrder[0]), 0.0) << "the vertices exist, unrecorded";
  o.skipSurfacePrefix = false;
  const MediaWalkResult all = walker.walk(o);
  ASSERT_EQ(all.vpls.size(), size_t(o.walks * o.depth)) << "a closed room: every walk has depth surface vertices";
  for (const WalkVpl& v : all.vpls) EXPECT_FALSE(v.medium);
  for (int k = 0; k < o.depth; ++k) EXPECT_NEAR(sum(all.fluxByOrder[size_t(k)]) / sum(all.allFluxByOrder[size_t(k)]), 1.0, 1e-9);
  // Order 1 on the floor: flux = P ρ_floor; the normal faces up (the side the path came from).
  const double p = sum(glm::dvec3(spotTotalPower(s.lights[0])));
  EXPECT_NEAR(sum(all.fluxByOrder[0]) / (0.725 * p), 1.0, 1e-4);
  for (const WalkVpl& v : all.vpls)
    if (v.order == 1) {
      EXPECT_NEAR(v.position.y, 0.0f, 1e-5f);
      EXPECT_NEAR(v.axis.y, 1.0f, 1e-5f);
    }
  o.walks = 0;
  o.skipSurfacePrefix = true;
  const MediaWalkResult none = walker.walk(o);
  EXPECT_TRUE(none.vpls.empty());
  EXPECT_EQ(none.walks, 0) << "nothing can be recorded, so nothing is walked";
  // With a medium, a recorded surface vertex always follows a medium vertex of its path.
  const Scene smoke = smokeRoom();
  const MediaWalker withMedium(smoke);
  o.walks = 2000;
  const MediaWalkResult r = withMedium.walk(o);
  int surface = 0;
  for (size_t i = 0; i < r.vpls.size(); ++i) {
    if (r.vpls[i].medium) continue;
    ++surface;
    EXPECT_GT(r.vpls[i].order, 1);
  }
  EXPECT_GT(surface, 0);
  EXPECT_LT(sum(r.fluxByOrder[0]), sum(r.allFluxByOrder[0]));
}

// ---- speed on cornell_smoke (printed) ---------------------------------------------------------------------------

TEST(MediaWalk, SpeedOnCornellSmoke) {
  ML_REQUIRE_ASSETS();
  const Scene s = loadScene(std::filesystem::path(ML_SOURCE_DIR) / "scenes" / "cornell_smoke.json", builtinProperties());
  ASSERT_FALSE(s.media.empty());
  const MediaWalker walker(s);
  for (int maxVpls : {1024, 4096}) {
    MediaWalkOptions o;
    o.maxVpls = maxVpls;
    o.depth = 8;
    MediaWalkResult r = walker.walk(o);  // warm
    double seconds = 0.0;
    const int repeats = 3;
    for (int i = 0; i < repeats; ++i) {
      o.seed = uint32_t(i + 1);
      r = walker.walk(o);
      seconds += r.seconds;
    }
    seconds /= repeats;
    int medium = 0;
    for (const WalkVpl& v : r.vpls) medium += v.medium ? 1 : 0;
    std::printf("cornell_smoke maxVpls %d depth 8: %zu VPLs (%d medium) from %d walks in %.2f ms: %.3g VPLs/s, %.3g walks/s\n",
                maxVpls, r.vpls.size(), medium, r.walks, seconds * 1e3, double(r.vpls.size()) / seconds,
                double(r.walks) / seconds);
    RecordProperty("vpls_per_s_" + std::to_string(maxVpls), std::to_string(double(r.vpls.size()) / seconds));
    RecordProperty("walks_per_s_" + std::to_string(maxVpls), std::to_string(double(r.walks) / seconds));
    EXPECT_GT(r.vpls.size(), size_t(maxVpls) * 9 / 10);
    EXPECT_LE(r.vpls.size(), size_t(maxVpls));
    expectAllFinite(r, o.depth, "cornell_smoke");
  }
}

}  // namespace
}  // namespace ml
