// Participating media on the CPU (engine/README.md, Formulas; passes/common/MediaMath.h): Henyey–Greenstein
// normalisation and mean cosine, transmittance through a constant grid, AVSM compression of known curves, the
// box filter and majorants, and the VDB loader (known grids written with OpenVDB, every refusal).
#include <gtest/gtest.h>

#include <cmath>
#include <cstring>
#include <fstream>

#include <glm/gtc/matrix_transform.hpp>

#include "TestSupport.h"
#include "passes/common/MediaMath.h"
#include "render/BuiltinProperties.h"
#include "scene/SceneLoader.h"
#include "scene/VdbHeader.h"
#include "scene/VdbLoader.h"

namespace ml {
namespace {

using media::kPi;

template <typename F>
void expectRefusal(F&& f, const std::string& file, const std::string& path, const std::string& words) {
  const InputError e = test::expectInputError(f);
  EXPECT_HAS(e.file(), file);
  EXPECT_EQ(e.jsonPath(), path) << e.what();
  EXPECT_HAS(std::string(e.what()), words);
}

TEST(MediaPhase, HenyeyGreensteinIntegratesToOneWithMeanCosineG) {
  for (double g : {-0.9, -0.3, 0.0, 0.3, 0.7, 0.9}) {
    // ∫ p dω = 2π ∫_{-1}^{1} p(μ) dμ; ⟨cos θ⟩ = 2π ∫ μ p(μ) dμ. Midpoint rule, fine enough for g = 0.9's peak.
    const int n = 400000;
    double integral = 0.0, mean = 0.0;
    for (int i = 0; i < n; ++i) {
      const double mu = -1.0 + (i + 0.5) * 2.0 / n;
      const double p = media::hgPhase(mu, g);
      integral += p;
      mean += mu * p;
    }
    integral *= 2.0 * kPi * 2.0 / n;
    mean *= 2.0 * kPi * 2.0 / n;
    EXPECT_NEAR(integral, 1.0, 1e-6) << "g = " << g;
    EXPECT_NEAR(mean, g, 1e-6) << "g = " << g;
  }
  EXPECT_NEAR(media::hgPhase(0.3, 0.0), 1.0 / (4.0 * kPi), 1e-15);
}

// A medium of constant density over a box [0, n]³ voxels of `voxel` m, translated by `origin`.
Medium constantBox(glm::ivec3 n, float density, float voxel, glm::vec3 origin, float scale) {
  Medium m;
  m.sigmaTScale = scale;
  DensityGrid& g = m.grid;
  g.size = n + 2;  // one voxel of zero padding
  g.indexOrigin = glm::ivec3(-1);
  g.values.assign(size_t(g.size.x) * g.size.y * g.size.z, 0.0f);
  for (int k = 1; k <= n.z; ++k)
    for (int j = 1; j <= n.y; ++j)
      for (int i = 1; i <= n.x; ++i) g.values[(size_t(k) * g.size.y + j) * g.size.x + i] = density;
  g.indexToWorld = glm::translate(glm::mat4(1.0f), origin) * glm::scale(glm::mat4(1.0f), glm::vec3(voxel));
  return m;
}

TEST(MediaTransmittance, ConstantBoxIsExpMinusSigmaTTimesDistance) {
  // Voxel centres 0..9 at 0.1 m: the constant part spans [-0.05, 0.95] m inside (trilinear fades over half a
  // voxel at each face). A ray along x at the box's centre through [0.05, 0.85] stays in the constant part.
  const Medium m = constantBox({10, 10, 10}, 2.0f, 0.1f, glm::vec3(0.0f), 1.5f);
  const double sigma = 3.0;  // 1/m
  const glm::dvec3 a(0.05, 0.45, 0.45), b(0.85, 0.45, 0.45);
  EXPECT_NEAR(media::transmittance(m, a, b, 200), std::exp(-sigma * 0.8), 1e-6);
  EXPECT_NEAR(media::sigmaT(m, glm::dvec3(0.45)), sigma, 1e-6);
  EXPECT_EQ(media::sigmaT(m, glm::dvec3(-1.0)), 0.0) << "outside the grid's box";
  // Through the whole box, faces included: the fade is symmetric, so the optical depth is σ · (10 voxels).
  const double whole = -std::log(media::transmittance(m, {-0.2, 0.45, 0.45}, {1.2, 0.45, 0.45}, 14000));
  EXPECT_NEAR(whole, sigma * 1.0, 2e-3);
}

// The exact T(depth) of a ray through a piecewise-constant σ_t profile, sampled every `h` m.
std::vector<media::Node> curve(const std::vector<std::pair<double, double>>& slabs, double length, double h) {
  std::vector<media::Node> out;
  double tau = 0.0;
  out.push_back({0.0, 1.0});
  for (double d = h; d <= length + 1e-12; d += h) {
    const double mid = d - 0.5 * h;
    for (const auto& [end, sigma] : slabs)
      if (mid < end) {
        tau += sigma * h;
        break;
      }
    out.push_back({d, std::exp(-tau)});
  }
  return out;
}

TEST(MediaAvsm, SixteenNodesFollowKnownCurvesWithin1e3) {
  // Homogeneous box: σ 1/m over [0, 1] m, then empty to 2 m. Two separated slabs: σ 0.5 over [0, 1], 0 over
  // [1, 2], σ 0.5 over [2, 3], 0 beyond.
  const auto box = curve({{1.0, 1.0}, {2.0, 0.0}}, 2.0, 1e-3);
  const auto slabs = curve({{1.0, 0.5}, {2.0, 0.0}, {3.0, 0.5}, {4.0, 0.0}}, 4.0, 1e-3);
  for (const auto* samples : {&box, &slabs}) {
    const std::vector<media::Node> nodes = media::avsmCompress(*samples, 16);
    ASSERT_EQ(nodes.size(), 16u);
    EXPECT_EQ(nodes.front().depth, samples->front().depth) << "the first node is kept";
    EXPECT_EQ(nodes.back().depth, samples->back().depth) << "the last node is kept";
    double worst = 0.0;
    for (const auto& s : *samples) worst = std::max(worst, std::abs(media::avsmLookup(nodes, s.depth) - s.t));
    EXPECT_LT(worst, 1e-3);
    std::printf("[ measure  ] AVSM 16 nodes: worst |T - exact| = %.2e\n", worst);
  }
  // Fewer nodes: coarser, but the endpoints and monotonicity hold.
  const auto four = media::avsmCompress(slabs, 4);
  for (size_t k = 1; k < four.size(); ++k) EXPECT_LE(four[k].t, four[k - 1].t + 1e-12);
  EXPECT_EQ(media::avsmLookup(four, -1.0), 1.0);
  EXPECT_NEAR(media::avsmLookup(four, 10.0), slabs.back().t, 1e-12);
}

// The compensation's distance sampling (compensate.frag newVertex, twin media::compensationDistance): the estimator
// τ σ_s (1 − b t²) / pdf(t) over stratified u has the closed-form mean ∫_0^r σ_s e^{−σ t}(1 − b t²) dt, whatever σ̄
// the distance was drawn with (the truncated exponential is a pdf on [0, r] for any σ̄; only its variance changes),
// never leaves [0, r], and with τ = e^{−σ̄ t} ("average") it is the constant (1 − e^{−σ̄ r}) / σ̄.
TEST(MediaCompensation, DistanceSamplingIsUnbiasedOnTheBoundingRegion) {
  const double sigmaT = 3.0, sigmaS = 2.4;
  for (double b : {1.0, 4.0, 16.0}) {
    const double r = 1.0 / std::sqrt(b);
    const double expected = media::compensationClosedForm(sigmaS, sigmaT, b, r);
    for (double sigmaBar : {sigmaT, 0.5 * sigmaT, 2.0 * sigmaT, 1e-7}) {
      const int n = 200000;
      double sum = 0.0;
      for (int i = 0; i < n; ++i) {
        const media::CompensationDistance d = media::compensationDistance(sigmaBar, r, (i + 0.5) / n);
        ASSERT_GE(d.t, 0.0);
        ASSERT_LE(d.t, r);
        sum += std::exp(-sigmaT * d.t) * sigmaS * std::max(1.0 - b * d.t * d.t, 0.0) * d.invPdf;
      }
      EXPECT_NEAR(sum / n / expected, 1.0, 1e-3) << "b " << b << " sigmaBar " << sigmaBar;
    }
    // "average": τ = e^{−σ̄ t} cancels the pdf's exponential.
    for (double u : {0.01, 0.5, 0.99}) {
      const media::CompensationDistance d = media::compensationDistance(sigmaT, r, u);
      EXPECT_NEAR(std::exp(-sigmaT * d.t) * d.invPdf, -std::expm1(-sigmaT * r) / sigmaT, 1e-12);
    }
  }
  // b → 0 with r = 1/√b huge: the compensation restores everything, σ_s / σ_t.
  EXPECT_NEAR(media::compensationClosedForm(sigmaS, sigmaT, 0.0, 1e3), sigmaS / sigmaT, 1e-9);
}

// The "march" form (compensationSegmentDistance, compensate.frag newVertex): with σ_t constant per segment, the
// estimator α · (1 − τ(r)) · (1 − b t²) has the mean ∫_0^r σ_s(t) τ(t) (1 − b t²) dt (numerical quadrature), and
// empty segments never receive a vertex.
TEST(MediaCompensation, SegmentSamplingIsUnbiasedInAHeterogeneousRegion) {
  const std::vector<double> sigma = {0.0, 4.0, 12.0, 0.5, 0.0, 7.0, 2.0, 0.0};
  const double albedo = 0.8;
  for (double b : {1.0, 4.0, 16.0}) {
    const double r = 1.0 / std::sqrt(b), h = r / double(sigma.size());
    double expected = 0.0, tau = 0.0;
    const int fine = 200000;
    for (int i = 0; i < fine; ++i) {
      const double t = (i + 0.5) * r / fine;
      const double s = sigma[std::min(size_t(t / h), sigma.size() - 1)];
      expected += albedo * s * std::exp(-(tau + 0.5 * s * r / fine)) * (1.0 - b * t * t) * r / fine;
      tau += s * r / fine;
    }
    const int n = 100000;
    double sum = 0.0;
    for (int i = 0; i < n; ++i) {
      const media::SegmentDistance d = media::compensationSegmentDistance(sigma, r, (i + 0.5) / n);
      ASSERT_GE(d.t, 0.0);
      ASSERT_LE(d.t, r);
      const size_t k = std::min(size_t(d.t / h), sigma.size() - 1);
      ASSERT_GT(sigma[k], 0.0) << "a vertex in an empty segment, t = " << d.t;
      sum += albedo * d.mass * std::max(1.0 - b * d.t * d.t, 0.0);
    }
    EXPECT_NEAR(sum / n / expected, 1.0, 2e-3) << "b " << b;
  }
  EXPECT_EQ(media::compensationSegmentDistance(std::vector<double>(8, 0.0), 0.5, 0.3).mass, 0.0);
}

TEST(MediaGrid, BoxFilterAndMajorants) {
  Medium m = constantBox({9, 4, 4}, 1.0f, 1.0f, glm::vec3(0.0f), 1.0f);  // size 11 x 6 x 6
  m.grid.values[(size_t(3) * 6 + 3) * 11 + 5] = 9.0f;
  const media::Downsampled d = media::downsample(m.grid, 4);
  EXPECT_EQ(d.factor, 3);
  EXPECT_EQ(d.size, glm::ivec3(4, 2, 2));
  double sumIn = 0.0, sumOut = 0.0;
  for (float v : m.grid.values) sumIn += v;
  for (float v : d.values) sumOut += v;
  EXPECT_NEAR(sumOut * 27.0, sumIn, 1e-4) << "the box filter keeps the total";
  glm::ivec3 bricks;
  const auto maj = media::brickMajorants(m.grid.values, m.grid.size, 4, &bricks);
  EXPECT_EQ(bricks, glm::ivec3(3, 2, 2));
  EXPECT_EQ(*std::max_element(maj.begin(), maj.end()), 9.0f);
  // Brick (0,0,0) covers texels 0..3 and its apron up to 4: the 9 at x = 5 is not in it, the 1s are.
  EXPECT_EQ(maj[0], 1.0f);
}

class MediaVdb : public ::testing::Test {
 protected:
  test::TempDir dir;
};

TEST_F(MediaVdb, KnownGridRoundTripsWithItsTransform) {
  // An asymmetric 3 x 2 x 2 grid at 0.5 m voxels, translated.
  const std::vector<float> v = {0, 1, 2, 3, 4, 5, 6, 7, 8, 9, 10, 11};
  const auto file = dir.path() / "known.vdb";
  writeVdbGrid(file, "density", {3, 2, 2}, v, 0.5, {1.0, 2.0, 3.0});
  VdbSource s;
  s.file = file;
  s.gridName = "density";
  s.sceneFile = "scene.json";
  s.jsonPath = "/media/0";
  const DensityGrid g = loadDensityGrid(s);
  EXPECT_EQ(g.size, glm::ivec3(5, 4, 4)) << "active box + one voxel of padding";
  EXPECT_EQ(g.indexOrigin, glm::ivec3(-1));
  for (int k = 0; k < 2; ++k)
    for (int j = 0; j < 2; ++j)
      for (int i = 0; i < 3; ++i) EXPECT_EQ(g.at(i + 1, j + 1, k + 1), v[size_t((k * 2 + j) * 3 + i)]);
  EXPECT_EQ(g.at(0, 0, 0), 0.0f);
  EXPECT_EQ(g.maxValue, 11.0f);
  // Voxel (2, 1, 1) is centred at world (1 + 2·0.5, 2 + 0.5, 3 + 0.5); its texture coordinate is its texel centre.
  const glm::vec4 uvw = g.worldToUvw() * glm::vec4(2.0f, 2.5f, 3.5f, 1.0f);
  EXPECT_NEAR(uvw.x, (3 + 0.5f) / 5.0f, 1e-6);
  EXPECT_NEAR(uvw.y, (2 + 0.5f) / 4.0f, 1e-6);
  EXPECT_NEAR(uvw.z, (2 + 0.5f) / 4.0f, 1e-6);
  // The Mitsuba volume: header, then the values x fastest.
  writeMitsubaVol(dir.path() / "known.vol", g);
  std::ifstream in(dir.path() / "known.vol", std::ios::binary);
  char magic[4];
  in.read(magic, 4);
  EXPECT_EQ(std::string(magic, 3), "VOL");
  EXPECT_EQ(int(magic[3]), 3);
  int32_t header[5];
  in.read(reinterpret_cast<char*>(header), sizeof(header));
  EXPECT_EQ(header[0], 1);
  EXPECT_EQ(header[1], 5);
  EXPECT_EQ(header[2], 4);
  EXPECT_EQ(header[3], 4);
  EXPECT_EQ(header[4], 1);
  float bbox[6];
  in.read(reinterpret_cast<char*>(bbox), sizeof(bbox));
  EXPECT_NEAR(bbox[0], 1.0f - 0.75f, 1e-5) << "texel 0 (padding) starts half a voxel before its centre";
  std::vector<float> data(80);
  in.read(reinterpret_cast<char*>(data.data()), 80 * sizeof(float));
  EXPECT_EQ(data[size_t((1 * 4 + 1) * 5 + 3)], 2.0f);
}

TEST_F(MediaVdb, RefusalsNameTheFileTheFieldAndTheGrids) {
  VdbSource s;
  s.sceneFile = "scene.json";
  s.jsonPath = "/media/0";
  s.gridName = "density";
  s.file = dir.path() / "missing.vdb";
  expectRefusal([&] { loadDensityGrid(s); }, "scene.json", "/media/0/vdb", "no such file");
  s.file = dir.write("not.vdb", "{\"json\": true}");
  expectRefusal([&] { loadDensityGrid(s); }, "scene.json", "/media/0/vdb", "not an OpenVDB file");
  s.file = dir.path() / "known.vdb";
  writeVdbGrid(s.file, "smoke", {1, 1, 1}, {1.0f}, 1.0, {0, 0, 0});
  expectRefusal([&] { loadDensityGrid(s); }, "scene.json", "/media/0/grid", "it has \"smoke\"");
  s.file = dir.path() / "vector.vdb";
  writeVdbVectorGrid(s.file, "density");
  expectRefusal([&] { loadDensityGrid(s); }, "scene.json", "/media/0/grid", "not scalar floats");
  s.file = dir.path() / "ls.vdb";
  writeVdbGrid(s.file, "density", {2, 2, 2}, std::vector<float>(8, -0.1f), 0.1, {0, 0, 0}, true);
  expectRefusal([&] { loadDensityGrid(s); }, "scene.json", "/media/0/grid", "level set");
  s.convertSdfToFog = true;
  const DensityGrid fog = loadDensityGrid(s);
  EXPECT_GT(fog.maxValue, 0.0f) << "sdfToFogVolume: inside the surface becomes density";
}

// The structure check before OpenVDB reads a file (scene/VdbHeader.h): files OpenVDB writes pass; a declared
// length or count beyond the file's end is refused before anything is allocated for it (found by fuzz_vdb: a
// 10 KB file whose metadata string declared 2.4 GB).
TEST_F(MediaVdb, StructureCheckRefusesLengthsBeyondTheFile) {
  const auto good = dir.path() / "good.vdb";
  writeVdbGrid(good, "density", {3, 2, 2}, std::vector<float>(12, 0.5f), 0.1, {0, 0, 0});
  EXPECT_EQ(checkVdbStructure(good), "");
  for (const char* asset : {"vdb_smoke/smoke.vdb", "vdb_sphere_levelset/sphere.vdb"}) {
    const auto p = std::filesystem::path(ML_SOURCE_DIR) / ".." / "shared" / "assets" / asset;
    if (std::filesystem::exists(p)) {
      EXPECT_EQ(checkVdbStructure(p), "") << p;
    }
  }
  std::ifstream in(good, std::ios::binary);
  const std::string bytes((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  auto variant = [&](const std::string& name, const std::string& content) {
    const auto p = dir.path() / name;
    std::ofstream(p, std::ios::binary) << content;
    return p;
  };
  // Every truncation of a valid file is refused by the check or left to OpenVDB, never accepted as more than it is.
  EXPECT_HAS(checkVdbStructure(variant("short.vdb", bytes.substr(0, 30))), "left");
  EXPECT_HAS(checkVdbStructure(variant("magic.vdb", "VDB?" + bytes.substr(4))), "magic number");
  // The file's metadata count sits after magic (8), version (4), library version (8), offsets flag (1), UUID (36).
  std::string huge = bytes;
  const uint32_t count = 0xFFFFFFF0u;
  std::memcpy(&huge[57], &count, 4);
  EXPECT_HAS(checkVdbStructure(variant("count.vdb", huge)), "metadata entries");
  // The file written here has no file metadata: the grid count (4 bytes) follows, then the first grid's name length.
  std::string longName = bytes;
  const uint32_t length = 2400000000u;
  std::memcpy(&longName[65], &length, 4);
  EXPECT_HAS(checkVdbStructure(variant("name.vdb", longName)), "2400000000 bytes");
  std::string old = bytes;
  const uint32_t version = 200;
  std::memcpy(&old[8], &version, 4);
  EXPECT_HAS(checkVdbStructure(variant("old.vdb", old)), "file format version 200");
  VdbSource s{variant("name2.vdb", longName), "density", false, "scene.json", "/media/0"};
  expectRefusal([&] { loadDensityGrid(s); }, "scene.json", "/media/0/vdb", "not an OpenVDB file");
}

TEST_F(MediaVdb, SceneFieldsAreChecked) {
  writeVdbGrid(dir.path() / "g.vdb", "density", {2, 2, 2}, std::vector<float>(8, 1.0f), 0.1, {0, 0, 0});
  auto scene = [&](const std::string& medium) {
    return dir.write("s.json", R"({"camera": {"position": [0, 0, 3], "target": [0, 0, 0], "up": [0, 1, 0], "fov_y_deg": 40},
      "materials": {"m": {"albedo": [0.5, 0.5, 0.5]}},
      "objects": [{"type": "quad", "material": "m", "size": [1, 1]}], "media": [)" + medium + "]}");
  };
  const Scene ok = loadScene(scene(R"({"vdb": "g.vdb", "sigma_t_scale": 2, "albedo": [0.5, 0.6, 0.7], "g": -0.5,
                                     "transform": {"translate": [1, 0, 0]}})"), builtinProperties());
  ASSERT_EQ(ok.media.size(), 1u);
  EXPECT_EQ(ok.media[0].sigmaTScale, 2.0f);
  EXPECT_NEAR(ok.media[0].grid.indexToWorld[3][0], 1.0f, 1e-6) << "the object transform applies after the VDB's";
  struct Bad {
    std::string medium, path, words;
  };
  for (const Bad& b : std::vector<Bad>{{R"({"vdb": "g.vdb", "g": 1})", "/media/0/g", "(-1, 1)"},
                                       {R"({"vdb": "g.vdb", "g": -1.5})", "/media/0/g", "(-1, 1)"},
                                       {R"({"vdb": "g.vdb", "sigma_t_scale": -1})", "/media/0/sigma_t_scale", ">= 0"},
                                       {R"({"vdb": "g.vdb", "albedo": [0.5, 1.5, 0]})", "/media/0/albedo/1", "[0, 1]"},
                                       {R"({"vdb": "g.vdb", "colour": 1})", "/media/0/colour", "unknown key"},
                                       {R"({"vdb": "nothere.vdb"})", "/media/0/vdb", "no such file"}})
    expectRefusal([&] { loadScene(scene(b.medium), builtinProperties()); }, "s.json", b.path, b.words);
}

}  // namespace
}  // namespace ml
