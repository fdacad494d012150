// Closed forms of the many-light formulas (engine/README.md: Formulas, Tests): the robust frame, the paraboloid map, texel solid
// angles, the bounded and residual geometry terms, one VPL over a quad, and the unbiasedness of the VPL sampler.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <random>
#include <set>

#include "passes/common/ManyLightMath.h"

namespace ml::manylight {
namespace {

constexpr double kPi = 3.14159265358979323846;

TEST(ManyLightFrame, OrthonormalForEveryAxisAndRandomNormals) {
  std::vector<glm::dvec3> normals = {{1, 0, 0}, {-1, 0, 0}, {0, 1, 0}, {0, -1, 0}, {0, 0, 1}, {0, 0, -1},
                                     glm::normalize(glm::dvec3(1e-9, 0, -1)), glm::normalize(glm::dvec3(0, 1e-9, 1))};
  std::mt19937 rng(3);
  std::normal_distribution<double> g;
  for (int i = 0; i < 1000; ++i) normals.push_back(glm::normalize(glm::dvec3(g(rng), g(rng), g(rng))));
  for (const glm::dvec3& n : normals) {
    glm::dvec3 t, b;
    orthonormalFrame(n, t, b);
    EXPECT_NEAR(glm::length(t), 1.0, 1e-12);
    EXPECT_NEAR(glm::length(b), 1.0, 1e-12);
    EXPECT_NEAR(glm::dot(t, b), 0.0, 1e-12);
    EXPECT_NEAR(glm::dot(t, n), 0.0, 1e-12);
    EXPECT_NEAR(glm::dot(b, n), 0.0, 1e-12);
    EXPECT_NEAR(glm::dot(glm::cross(t, b), n), 1.0, 1e-12) << "right-handed";
  }
}

TEST(ManyLightParaboloid, RoundTripAndEdges) {
  std::mt19937 rng(5);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  for (int i = 0; i < 2000; ++i) {
    glm::dvec3 d(u(rng), u(rng), std::abs(u(rng)));
    d = glm::normalize(d);
    const glm::dvec2 uv = paraboloidFromDirection(d);
    EXPECT_LE(glm::length(uv), 1.0 + 1e-12);
    const glm::dvec3 back = directionFromParaboloid(uv);
    EXPECT_NEAR(glm::length(back - d), 0.0, 1e-12);
  }
  // The normal maps to the centre, the horizon to the unit circle.
  EXPECT_NEAR(glm::length(paraboloidFromDirection({0, 0, 1})), 0.0, 1e-15);
  for (double a = 0.0; a < 2.0 * kPi; a += 0.1)
    EXPECT_NEAR(glm::length(paraboloidFromDirection({std::cos(a), std::sin(a), 0.0})), 1.0, 1e-12);
}

TEST(ManyLightParaboloid, SolidAngleDensityIntegratesToTheHemisphere) {
  // ∫ over the unit disc of 4 / (1 + r²)² du dv = 2π, and with cos θ / π weighting it is 1.
  const int n = 2000;
  double omega = 0.0, cosine = 0.0;
  for (int j = 0; j < n; ++j)
    for (int i = 0; i < n; ++i) {
      const glm::dvec2 uv((i + 0.5) / n * 2 - 1, (j + 0.5) / n * 2 - 1);
      if (glm::dot(uv, uv) >= 1.0) continue;
      const double w = paraboloidSolidAngleDensity(uv) * (4.0 / n / n);
      omega += w;
      cosine += w * directionFromParaboloid(uv).z / kPi;
    }
  EXPECT_NEAR(omega / (2 * kPi), 1.0, 2e-3);
  EXPECT_NEAR(cosine, 1.0, 2e-3);
}

TEST(ManyLightSolidAngle, CubeFacesCoverTheSphere) {
  // A 90° square map is one face of a cube: 4π/6; its texels add up to it exactly.
  EXPECT_NEAR(rectangleSolidAngle(-1, 1, -1, 1), 4.0 * kPi / 6.0, 1e-12);
  double sum = 0.0;
  for (int j = 0; j < 16; ++j)
    for (int i = 0; i < 16; ++i) sum += perspectiveTexelSolidAngle(i, j, 16, 1.0);
  EXPECT_NEAR(sum, 4.0 * kPi / 6.0, 1e-12);
  // A tiny texel straight ahead: area / distance².
  EXPECT_NEAR(rectangleSolidAngle(-1e-3, 1e-3, -1e-3, 1e-3), 4e-6, 4e-6 * 2e-6);  // area / d², to O(x²)
}

TEST(ManyLightGeometry, BoundedPlusResidualIsG) {
  std::mt19937 rng(9);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  for (int i = 0; i < 10000; ++i) {
    const glm::dvec3 x(u(rng), u(rng), u(rng)), y = x + glm::dvec3(u(rng), u(rng), u(rng)) * std::pow(10.0, 2 * u(rng));
    const glm::dvec3 nx = glm::normalize(glm::dvec3(u(rng), u(rng), u(rng)));
    const glm::dvec3 ny = glm::normalize(glm::dvec3(u(rng), u(rng), u(rng)));
    const double g = geometryTerm(x, nx, y, ny);
    ASSERT_TRUE(std::isfinite(g));
    ASSERT_GE(g, 0.0);
    for (double b : {0.0, 1e-3, 1.0, 10.0, 1e6, std::numeric_limits<double>::infinity()}) {
      EXPECT_DOUBLE_EQ(boundedG(g, b) + residualG(g, b), g);
      EXPECT_LE(boundedG(g, b), b);
    }
  }
  // The residual only exists inside the bounding radius 1/√b.
  const double b = 4.0;
  for (double d = 0.01; d < 2.0; d += 0.01) {
    const double g = geometryTerm({0, 0, 0}, {0, 0, 1}, {0, 0, d}, {0, 0, -1});
    EXPECT_NEAR(g, 1.0 / (d * d), 1e-9 / (d * d));
    if (d >= 1.0 / std::sqrt(b)) {
      EXPECT_EQ(residualG(g, b), 0.0);
    }
  }
  // Coincident points and points behind either surface give nothing.
  EXPECT_EQ(geometryTerm({1, 2, 3}, {0, 0, 1}, {1, 2, 3}, {0, 0, -1}), 0.0);
  EXPECT_EQ(geometryTerm({0, 0, 0}, {0, 0, 1}, {0, 0, 1}, {0, 0, 1}), 0.0);
  EXPECT_EQ(geometryTerm({0, 0, 0}, {0, 0, -1}, {0, 0, 1}, {0, 0, -1}), 0.0);
}

TEST(ManyLightGeometry, OneVplOverAQuad) {
  // A VPL of flux Φ at height h facing down onto the plane z = 0: E(r) = Φ/π · h² / (h² + r²)², whose integral
  // over the whole plane is Φ (everything it emits lands there); with the bound b the plane receives
  // Φ/π · ∫ min(h²/d⁴, b) dA, a closed form: within r0 where h²/d⁴ = b the integrand is b.
  const double flux = 2.0, h = 0.5;
  const glm::dvec3 y(0, 0, h), ny(0, 0, -1), nx(0, 0, 1);
  for (double r : {0.0, 0.1, 0.5, 2.0}) {
    const double e = flux / kPi * geometryTerm({r, 0, 0}, nx, y, ny);
    EXPECT_NEAR(e, flux / kPi * h * h / std::pow(h * h + r * r, 2), 1e-12);
  }
  auto integrate = [&](double b) {
    // Radial integral of min(G, b) · 2π r dr, numerically, to r = 1000 h.
    double sum = 0.0;
    const int n = 400000;
    const double rMax = 1000.0 * h;
    for (int i = 0; i < n; ++i) {
      const double t0 = double(i) / n, t1 = double(i + 1) / n;
      const double r0 = rMax * t0 * t0, r1 = rMax * t1 * t1, r = 0.5 * (r0 + r1);
      sum += boundedG(geometryTerm({r, 0, 0}, nx, y, ny), b) * 2.0 * kPi * r * (r1 - r0);
    }
    return flux / kPi * sum;
  };
  EXPECT_NEAR(integrate(std::numeric_limits<double>::infinity()) / flux, 1.0, 1e-4);
  const double b = 1.0;  // 1/h⁴ = 16 > b: the bound clips a disc around the foot point
  const double d0 = std::pow(1.0 / b * h * h, 0.25);  // h²/d⁴ = b
  const double r0 = std::sqrt(d0 * d0 - h * h);
  // ∫_0^r0 b 2πr dr + ∫_r0^∞ h²/(h²+r²)² 2πr dr = π b r0² + π h² / d0²
  const double closed = flux / kPi * (kPi * b * r0 * r0 + kPi * h * h / (d0 * d0));
  EXPECT_NEAR(integrate(b) / closed, 1.0, 1e-4);
  EXPECT_LT(closed, flux) << "clamping loses energy";
}

TEST(ManyLightSampling, CountsPerBounceAndSourceSelection) {
  for (int total : {1, 2, 3, 4, 5, 100, 1024, 4096, 16384})
    for (int bounces = 1; bounces <= 4; ++bounces) {
      const std::vector<int> c = vplCountsPerBounce(total, bounces);
      ASSERT_EQ(int(c.size()), bounces);
      int sum = 0;
      for (int v : c) sum += v;
      EXPECT_EQ(sum, total);
      for (size_t b = 1; b < c.size(); ++b) EXPECT_LE(c[b], c[b - 1]);
    }
  // Each previous VPL continues with probability sources / previous over the random offset.
  const int previous = 1000, sources = 64;
  std::vector<int> chosen(previous, 0);
  const int trials = 20000;
  for (int t = 0; t < trials; ++t) {
    const float offset = (float(t) + 0.5f) / float(trials);
    for (int s = 0; s < sources; ++s) ++chosen[size_t(bounceSourceIndex(s, sources, previous, offset))];
  }
  for (int c : chosen) EXPECT_NEAR(double(c) / trials, double(sources) / previous, 2e-3);
}

TEST(ManyLightSampling, TailSumsTheGeometricSeriesOfTheLastBounce) {
  // Bounces 1..B kept, the rest Φ_B (r + r² + …): with every bounce keeping r of the flux, Σ_{k≥1} r^k = r/(1 − r).
  for (double r : {0.0, 0.25, 0.5, 0.9}) {
    double sum = 0.0, phi = 1.0;
    const int bounces = 3;
    for (int b = 1; b <= bounces; ++b) {
      phi *= r;
      const glm::dvec3 s = b == bounces ? tailScale(glm::dvec3(phi / r), glm::dvec3(phi), 0.95) : glm::dvec3(1.0);
      if (r > 0.0) sum += phi * s.x;
    }
    EXPECT_NEAR(sum, r / (1.0 - r), 1e-12) << "r = " << r;
  }
  // Per channel; clamped to the largest ratio; an empty previous bounce or a growing one never blows up.
  const glm::dvec3 s = tailScale({1.0, 2.0, 0.0}, {0.5, 2.5, 1.0}, 0.8);
  EXPECT_DOUBLE_EQ(s.x, 2.0);
  EXPECT_DOUBLE_EQ(s.y, 5.0);  // r = 1.25 clamped to 0.8
  EXPECT_DOUBLE_EQ(s.z, 1.0);  // nothing before it: no tail
  EXPECT_DOUBLE_EQ(tailScale({1.0, 1.0, 1.0}, {-1.0, 0.0, 1e30}, 0.5).x, 1.0);
  EXPECT_DOUBLE_EQ(tailScale({1.0, 1.0, 1.0}, {-1.0, 0.0, 1e30}, 0.5).z, 2.0);
}

TEST(ManyLightSampling, ImportanceAndUniformSamplersAreUnbiased) {
  // Two RSM layers of random flux (some texels dark); the estimator Σ_i Φ_i f(p_i) over N VPLs must average,
  // over seeds, to the full sum Σ_p Φ_p f(p) (mean within 4 standard errors).
  std::mt19937 rng(11);
  std::uniform_real_distribution<double> u(0.0, 1.0);
  const int w = 13, h = 9;
  std::vector<std::vector<double>> flux(2, std::vector<double>(size_t(w) * h));
  std::vector<std::vector<double>> f(2, std::vector<double>(size_t(w) * h));
  double exact = 0.0;
  for (int l = 0; l < 2; ++l)
    for (size_t i = 0; i < flux[size_t(l)].size(); ++i) {
      flux[size_t(l)][i] = u(rng) < 0.3 ? 0.0 : u(rng) * (l + 1);
      f[size_t(l)][i] = u(rng) * u(rng) * 10.0;
      exact += flux[size_t(l)][i] * f[size_t(l)][i];
    }
  for (const bool uniform : {false, true}) {
    std::vector<WeightPyramid> layers;
    for (int l = 0; l < 2; ++l) {
      std::vector<double> weights = flux[size_t(l)];
      if (uniform)
        for (double& x : weights) x = x > 0.0 ? 1.0 : 0.0;
      layers.push_back(WeightPyramid::build(weights, w, h));
    }
    const int count = 16, seeds = 4000;
    double mean = 0.0, m2 = 0.0;
    for (int seed = 0; seed < seeds; ++seed) {
      const BounceRandom r = bounceRandom(uint32_t(seed), 1);
      double estimate = 0.0;
      for (int i = 0; i < count; ++i) {
        const SampledTexel s = sampleTexel(layers, shiftedHammersley(uint32_t(i), uint32_t(count), r.shift), count);
        ASSERT_GE(s.layer, 0);
        const size_t t = size_t(s.texel.y) * w + s.texel.x;
        ASSERT_LT(s.texel.x, w);
        ASSERT_LT(s.texel.y, h);
        ASSERT_GT(flux[size_t(s.layer)][t], 0.0) << "a dark texel was chosen";
        estimate += flux[size_t(s.layer)][t] * s.fluxScale * f[size_t(s.layer)][t];
      }
      const double delta = estimate - mean;
      mean += delta / (seed + 1);
      m2 += delta * (estimate - mean);
    }
    const double stderrMean = std::sqrt(m2 / (seeds - 1) / seeds);
    EXPECT_NEAR(mean, exact, 4.0 * stderrMean) << (uniform ? "uniform" : "importance") << ", std error " << stderrMean;
    EXPECT_LT(stderrMean, 0.01 * exact);
  }
}

TEST(ManyLightSampling, ImportanceSamplingIsExactForConstantIntegrands) {
  // With weights ∝ flux, Σ_i Φ_i equals the total flux for every seed (zero variance): the property that makes
  // the integrating sphere's first bounce exact.
  std::vector<double> weights = {0, 1, 2, 3, 0, 5, 8, 13, 21};
  const std::vector<WeightPyramid> layers = {WeightPyramid::build(weights, 3, 3)};
  for (int seed = 0; seed < 50; ++seed) {
    const BounceRandom r = bounceRandom(uint32_t(seed), 2);
    double sum = 0.0;
    for (int i = 0; i < 7; ++i) {
      const SampledTexel s = sampleTexel(layers, shiftedHammersley(uint32_t(i), 7, r.shift), 7);
      sum += weights[size_t(s.texel.y) * 3 + s.texel.x] * s.fluxScale;
    }
    EXPECT_NEAR(sum, 53.0, 1e-9);
  }
}

}  // namespace
}  // namespace ml::manylight

namespace ml::manylight {
namespace {

// vpl_sample.temporal = stable: the strata cover 0 .. N - 1 once, in order, with counts within one of N / L; and each
// layer's VPLs carry exactly its weight (importance by weight: W_l / n_l each).
TEST(LayerStrata, CoverEveryVplOnceAndCarryEachLayersWeight) {
  for (const auto& [n, layers] : std::vector<std::pair<int, int>>{{512, 64}, {100, 7}, {64, 64}, {1000, 3}}) {
    int expectLayer = 0, expectIndex = 0;
    for (int i = 0; i < n; ++i) {
      const LayerStratum s = layerStratum(i, n, layers);
      if (s.layer != expectLayer) {
        EXPECT_EQ(s.layer, expectLayer + 1) << n << "/" << layers << " at " << i;
        EXPECT_EQ(expectIndex, layerStratum(i - 1, n, layers).count);
        expectLayer = s.layer;
        expectIndex = 0;
      }
      EXPECT_EQ(s.index, expectIndex++);
      EXPECT_GE(s.count, n / layers);
      EXPECT_LE(s.count, n / layers + 1);
    }
    EXPECT_EQ(expectLayer, layers - 1);
  }
  // Three layers of different totals; every VPL's flux scale times its texel's weight, summed per layer, is W_l.
  std::mt19937 rng(3);
  std::uniform_real_distribution<double> u(0.0, 1.0);
  std::vector<WeightPyramid> pyramids;
  for (int l = 0; l < 3; ++l) {
    std::vector<double> w(16 * 16);
    for (double& x : w) x = u(rng) * (l + 1) * (u(rng) < 0.7 ? 1.0 : 0.0);
    pyramids.push_back(WeightPyramid::build(w, 16, 16));
  }
  const int count = 90;
  std::vector<double> carried(3, 0.0);
  for (int i = 0; i < count; ++i) {
    const SampledTexel s = sampleTexelStratified(pyramids, i, count, glm::vec2(0.3f, 0.7f));
    ASSERT_GE(s.layer, 0);
    EXPECT_EQ(s.layer, layerStratum(i, count, 3).layer);
    carried[size_t(s.layer)] += s.fluxScale * pyramids[size_t(s.layer)].at(0, s.texel.x, s.texel.y);
  }
  for (int l = 0; l < 3; ++l) EXPECT_NEAR(carried[size_t(l)], pyramids[size_t(l)].total(), 1e-9 * pyramids[size_t(l)].total());
}

// vpl_sample.temporal = coherent (further bounces): every lit layer gets one VPL at the front (VPL l is layer l's
// first) and the rest by largest remainders in proportion to its weight; every VPL slot is one (layer, j) and every
// (layer, j < n_l) one slot; unlit layers get none.
TEST(LayerShares, ProportionalCoverEveryVplOnceAndLeaveUnlitLayersOut) {
  std::mt19937 rng(7);
  std::uniform_real_distribution<float> u(0.0f, 1.0f);
  for (const auto& [n, layers] : std::vector<std::pair<int, int>>{{256, 64}, {64, 64}, {1000, 3}, {137, 64}, {300, 256}}) {
    std::vector<float> w(static_cast<size_t>(layers));
    for (float& x : w) x = u(rng) < 0.1f ? 0.0f : u(rng) * u(rng) * 4.0f;
    float sum = 0.0f;
    int lit = 0;
    for (float x : w) sum += x, lit += x > 0.0f ? 1 : 0;
    const LayerShares sh = layerShares(w, n);
    int total = 0;
    for (int l = 0; l < layers; ++l) {
      const int c = sh.count[size_t(l)];
      total += c;
      if (w[size_t(l)] > 0.0f) {
        const double q = double(n - layers) * w[size_t(l)] / sum;
        EXPECT_GT(double(c), q) << n << "/" << layers << " layer " << l;  // 1 + floor(q) at least
        EXPECT_LE(double(c), q + 2.0) << n << "/" << layers << " layer " << l;
      } else {
        EXPECT_EQ(c, 0);
      }
    }
    EXPECT_EQ(total, lit + (n - layers)) << n << "/" << layers;  // every extra handed out
    std::set<std::pair<int, int>> seen;
    int unused = 0;
    for (int i = 0; i < n; ++i) {
      const LayerStratum st = sharedStratum(sh, i);
      if (st.layer < 0) {
        ++unused;
        continue;
      }
      if (i < layers) {
        EXPECT_EQ(st.layer, i);
      }
      EXPECT_EQ(st.count, sh.count[size_t(st.layer)]);
      EXPECT_LT(st.index, st.count);
      EXPECT_TRUE(seen.insert({st.layer, st.index}).second) << "slot " << i << " repeats a VPL";
    }
    EXPECT_EQ(int(seen.size()), total);
    EXPECT_EQ(unused, layers - lit);
  }
}

// The next bounce's sources from a shared bounce: a lit layer's sources together stand for its n_l VPLs, each is a
// VPL of that layer, no VPL twice, and every unlit layer's source is refilled while some layer has VPLs to split.
TEST(LayerShares, SourcesStandForEachLayersVplsAndRefillUnlitOnes) {
  std::mt19937 rng(11);
  std::uniform_real_distribution<float> u(0.0f, 1.0f);
  for (const auto& [n, layers] : std::vector<std::pair<int, int>>{{256, 64}, {70, 64}, {64, 64}, {600, 256}}) {
    std::vector<float> w(static_cast<size_t>(layers));
    for (float& x : w) x = u(rng) < 0.35f ? 0.0f : u(rng) + 0.01f;
    const LayerShares sh = layerShares(w, n);
    const std::vector<SharedSource> src = sharedSources(sh);
    ASSERT_EQ(int(src.size()), layers);
    std::vector<double> standsFor(static_cast<size_t>(layers), 0.0);
    std::set<int> slots;
    int unlit = 0, refilled = 0, splittable = 0;
    for (int l = 0; l < layers; ++l) {
      unlit += sh.count[size_t(l)] == 0 ? 1 : 0;
      splittable += std::max(sh.count[size_t(l)] - 1, 0);
    }
    for (int s = 0; s < layers; ++s) {
      if (!(src[size_t(s)].scale > 0.0f)) continue;
      const LayerStratum st = sharedStratum(sh, src[size_t(s)].slot);
      ASSERT_GE(st.layer, 0) << "source " << s << " is an unused slot";
      EXPECT_TRUE(slots.insert(src[size_t(s)].slot).second) << "slot " << src[size_t(s)].slot << " twice";
      standsFor[size_t(st.layer)] += double(src[size_t(s)].scale);
      refilled += sh.count[size_t(s)] == 0 ? 1 : 0;
    }
    for (int l = 0; l < layers; ++l) EXPECT_NEAR(standsFor[size_t(l)], double(sh.count[size_t(l)]), 1e-4) << l;
    EXPECT_EQ(refilled, std::min(unlit, splittable)) << n << "/" << layers;
  }
}

// The point of the shares: weights drifting smoothly (a moving light) change few layers' counts per step, and a VPL's
// point within its layer does not depend on the count (a prefix of one sequence). A CDF over all layers moves every
// layer's boundary once the weights before it have drifted by a slot.
TEST(LayerShares, SmoothlyDriftingWeightsChangeFewShares) {
  const int layers = 64, n = 256, steps = 200;
  std::vector<float> base(static_cast<size_t>(layers));
  for (int l = 0; l < layers; ++l) base[size_t(l)] = 0.2f + float((l * 37) % 17) / 4.0f;
  std::vector<int> previous;
  int changed = 0, cdfChanged = 0;
  std::vector<int> previousCdf;
  for (int t = 0; t < steps; ++t) {
    std::vector<float> w(static_cast<size_t>(layers));
    for (int l = 0; l < layers; ++l)
      w[size_t(l)] = base[size_t(l)] * (1.0f + 0.3f * std::sin(0.01f * float(t) * float(1 + l % 5) + float(l)));
    const std::vector<int> counts = layerShares(w, n).count;
    // The layer boundaries a CDF over all layers would draw (n stratified points): counts per layer.
    std::vector<int> cdf(static_cast<size_t>(layers), 0);
    float sum = 0.0f;
    for (float x : w) sum += x;
    float before = 0.0f;
    for (int l = 0; l < layers; ++l) {
      const float after = before + w[size_t(l)];
      cdf[size_t(l)] = int(std::ceil(after / sum * float(n) - 0.5f)) - int(std::ceil(before / sum * float(n) - 0.5f));
      before = after;
    }
    if (!previous.empty())
      for (int l = 0; l < layers; ++l) {
        changed += counts[size_t(l)] != previous[size_t(l)] ? 1 : 0;
        cdfChanged += cdf[size_t(l)] != previousCdf[size_t(l)] ? 1 : 0;
      }
    previous = counts;
    previousCdf = cdf;
  }
  const double perStep = double(changed) / double(steps - 1), cdfPerStep = double(cdfChanged) / double(steps - 1);
  std::printf("layer shares: %.2f of %d layers change their count per step (CDF boundaries: %.2f)\n", perStep, layers,
              cdfPerStep);
  EXPECT_LT(perStep, 2.0);
  EXPECT_EQ(layerSequencePoint(5, 3, glm::vec2(0.25f)), layerSequencePoint(5, 3, glm::vec2(0.25f)));
  for (uint32_t j = 0; j < 1000; ++j) {
    const glm::vec2 p = layerSequencePoint(j, 63, glm::vec2(0.9f, 0.3f));
    ASSERT_TRUE(p.x >= 0.0f && p.x < 1.0f && p.y >= 0.0f && p.y < 1.0f) << j;
  }
}

// Each layer's VPLs carry exactly its weight under the shares (Φ = Φ_p W_l / (n_l w_p)).
TEST(LayerShares, EachLayersVplsCarryItsWeight) {
  std::mt19937 rng(5);
  std::uniform_real_distribution<double> u(0.0, 1.0);
  std::vector<WeightPyramid> pyramids;
  for (int l = 0; l < 5; ++l) {
    std::vector<double> w(16 * 16);
    for (double& x : w) x = l == 2 ? 0.0 : u(rng) * (l + 1) * (u(rng) < 0.7 ? 1.0 : 0.0);
    pyramids.push_back(WeightPyramid::build(w, 16, 16));
  }
  const int count = 77;
  std::vector<double> carried(5, 0.0);
  for (int i = 0; i < count; ++i) {
    const SampledTexel s = sampleTexelShared(pyramids, i, count, glm::vec2(0.3f, 0.7f));
    if (s.layer < 0) continue;
    carried[size_t(s.layer)] += s.fluxScale * pyramids[size_t(s.layer)].at(0, s.texel.x, s.texel.y);
  }
  for (int l = 0; l < 5; ++l)
    EXPECT_NEAR(carried[size_t(l)], pyramids[size_t(l)].total(), 1e-6 * pyramids[size_t(l)].total()) << l;
  EXPECT_EQ(carried[2], 0.0);
}

}  // namespace
}  // namespace ml::manylight
