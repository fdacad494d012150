// ssbc vs CPU evaluations (engine/README.md: Formulas, Tests): one residual iteration in a concave corner against numerical
// integration of the closed-form bracket, hierarchical against brute force, the integrating sphere, and
// hard cases.
#include "GpuTestUtil.h"
#include "passes/common/ManyLightMath.h"
#include "passes/ssbc/SsbcPass.h"
#include "shared/Ssbc.h"
#include "scene/SpotFalloff.h"
#include "shared/Vpl.h"

namespace ml::gputest {
namespace {

class SsbcGpu : public GpuTest {};

constexpr double kPi = 3.14159265358979323846;

// A floor (y = 0, albedo 0.7) and a back wall (z = 0, albedo 0.5) meeting at a right angle, lit by a spot light;
// the camera looks into the corner so that the bounding radius around the tested pixels is on screen.
std::string cornerSceneJson() {
  return R"({"version": 1,
    "camera": {"position": [0, 1.3, 1.6], "target": [0, 0.25, 0], "up": [0, 1, 0], "fov_y_deg": 55},
    "materials": {"floor": {"albedo": [0.7, 0.7, 0.7]}, "wall": {"albedo": [0.5, 0.5, 0.5]}},
    "objects": [
      {"type": "quad", "material": "floor", "size": [4, 3], "transform": {"translate": [0, 0, 1.5], "rotate_deg": [1, 0, 0, -90]}},
      {"type": "quad", "material": "wall", "size": [4, 3], "transform": {"translate": [0, 1.5, 0]}}],
    "lights": [{"type": "spot", "position": [0.3, 0.9, 0.8], "direction": [-0.2, -0.6, -0.7], "intensity": [3, 3, 3],
                "cutoff_angle_deg": 60, "beam_width_deg": 45}]})";
}

std::vector<gpu::VplGpu> readVpls(const Renderer& renderer, int count) {
  std::vector<gpu::VplGpu> v(static_cast<size_t>(count));
  renderer.resources().getBuffer("vpl_sample.vpls").read(0, v.size() * sizeof(gpu::VplGpu), v.data());
  return v;
}

struct Surface {
  glm::dvec3 normal;
  double albedo;
};
// The bracket T L_e + T_b L^ at a point of the corner: direct light (no occluders) + the VPLs' bounded light.
double bracket(const Scene& scene, const std::vector<gpu::VplGpu>& vpls, double bound, const glm::dvec3& y,
               const Surface& s) {
  const SpotLight& light = scene.lights[0];
  const glm::dvec3 toLight = glm::dvec3(light.position) - y;
  const double d2 = glm::dot(toLight, toLight);
  const double cosTheta = std::max(0.0, glm::dot(s.normal, toLight / std::sqrt(d2)));
  double l = s.albedo / kPi * double(spotIntensityTowards(light, glm::vec3(y)).x) * cosTheta / d2;
  for (const gpu::VplGpu& v : vpls) {
    if (v.positionBounce.w == 0.0f) continue;
    const double g = manylight::geometryTerm(y, s.normal, glm::dvec3(v.positionBounce), glm::dvec3(v.normal));
    l += s.albedo / kPi * double(v.flux.x) / kPi * manylight::boundedG(g, bound);
  }
  return l;
}

// (T_r bracket)(x) by a fine midpoint rule over the other surface of the corner (the receiver's own plane sends
// nothing), within the bounding radius.
double residualTransport(const Scene& scene, const std::vector<gpu::VplGpu>& vpls, double bound,
                         const glm::dvec3& x, bool onFloor) {
  const Surface floor{{0, 1, 0}, 0.7}, wall{{0, 0, 1}, 0.5};
  const Surface& receiver = onFloor ? floor : wall;
  const Surface& other = onFloor ? wall : floor;
  const double rb = 1.0 / std::sqrt(bound);
  const int n = 400;
  const double h = 2.0 * rb / n;
  double sum = 0.0;
  for (int i = 0; i < n; ++i)
    for (int j = 0; j < n; ++j) {
      const double u = x.x - rb + (i + 0.5) * h, v = (j + 0.5) * h * 0.5;  // v: distance from the crease
      const double dv = h * 0.5;
      const glm::dvec3 y = onFloor ? glm::dvec3(u, v, 0.0) : glm::dvec3(u, 0.0, v);
      const double g = manylight::geometryTerm(x, receiver.normal, y, other.normal);
      const double r = manylight::residualG(g, bound);
      if (r <= 0.0) continue;
      sum += r * bracket(scene, vpls, bound, y, other) * h * dv;
    }
  return receiver.albedo / kPi * sum;
}

TEST_F(SsbcGpu, OneIterationInAConcaveCornerMatchesNumericalIntegration) {
  const Scene scene = loadSceneText(cornerSceneJson());
  const glm::ivec2 size(128, 128);
  const double bound = 16.0;  // bounding radius 25 cm
  Renderer renderer(scene, makeSettings(scene, size, {"vpl_sample.count=16", "vpl_sample.bounces=1",
                                                      "vpl_gather.visibility=none", "vpl_gather.bound=16",
                                                      "ssbc.iterations=1", "ssbc.integrator=brute"}));
  const LayeredImage img = renderLayers(renderer, scene.camera, {"compensation_1", "ssbc_samples"});
  const std::vector<gpu::VplGpu> vpls = readVpls(renderer, 16);
  int nc = 0;
  const std::vector<float> pos = readResourceTopDown(renderer, "gbuffer.position", &nc);
  double worst = 0.0, sumGpu = 0.0, sumCpu = 0.0;
  int tested = 0;
  for (int py = 4; py < size.y - 4; py += 3)
    for (int px = 30; px < size.x - 30; px += 7) {
      const size_t i = (size_t(py) * size.x + px) * 4;
      if (pos[i + 3] == 0.0f) continue;
      const glm::dvec3 x(pos[i], pos[i + 1], pos[i + 2]);
      const bool onFloor = std::abs(x.y) < 1e-4;
      const double distanceToCrease = onFloor ? x.z : x.y;
      // Away from the crease (pixel-sized cells resolve the 1/d² there) and from the surfaces' far edges.
      if (distanceToCrease < 0.08 || distanceToCrease > 0.2 || std::abs(x.x) > 1.0) continue;
      ASSERT_EQ(layer(img, "ssbc_samples").at(px, py, 1), 0.0f) << "window not capped";
      const double cpu = residualTransport(scene, vpls, bound, x, onFloor);
      const double gpu = layer(img, "compensation_1").at(px, py, 0);
      sumGpu += gpu;
      sumCpu += cpu;
      worst = std::max(worst, relativeError(gpu, cpu, 1e-6));
      ++tested;
    }
  std::printf("ssbc corner, b = 16: %d pixels, energy GPU / CPU %.4f, worst relative error %.3f\n", tested,
              sumGpu / sumCpu, worst);
  EXPECT_GT(tested, 20);
  EXPECT_NEAR(sumGpu / sumCpu, 1.0, 0.03);
  EXPECT_LT(worst, 0.08);
}

double sumOf(const ImageLayer& l) {
  double s = 0.0;
  for (int y = 0; y < l.height; ++y)
    for (int x = 0; x < l.width; ++x) s += l.at(x, y, 0) + l.at(x, y, 1) + l.at(x, y, 2);
  return s;
}

// ‖a − b‖ / ‖b‖ over RGB.
double relativeL2(const ImageLayer& a, const ImageLayer& b) {
  double num = 0.0, den = 0.0;
  for (size_t i = 0; i < b.data.size(); ++i) {
    if (i % 4 == 3) continue;
    const double d = double(a.data[i]) - b.data[i];
    num += d * d;
    den += double(b.data[i]) * b.data[i];
  }
  return std::sqrt(num / den);
}

TEST_F(SsbcGpu, HierarchicalAgreesWithBruteForce) {
  const Scene scene = loadSceneFile(shippedScene("cornell_spot.json"));
  const glm::ivec2 size(96, 96);
  auto render = [&](const std::string& integrator) {
    Renderer renderer(scene, makeSettings(scene, size, {"vpl_sample.count=256", "ssbc.iterations=2",
                                                        "ssbc.integrator=" + integrator}));
    return renderLayers(renderer, scene.camera, {"compensation", "compensation_1", "compensation_2", "ssbc_samples"});
  };
  const LayeredImage brute = render("brute"), hier = render("hierarchical");
  for (const char* name : {"compensation_1", "compensation_2", "compensation"}) {
    const double ratio = sumOf(layer(hier, name)) / sumOf(layer(brute, name));
    const double error = relativeL2(layer(hier, name), layer(brute, name));
    std::printf("ssbc hierarchical vs brute, %s: energy %.4f, relative L2 error %.4f\n", name, ratio, error);
    EXPECT_NEAR(ratio, 1.0, 0.02) << name;
    EXPECT_LT(error, 0.05) << name;
  }
  const double hierSamples = sumOf(layer(hier, "ssbc_samples")), bruteSamples = sumOf(layer(brute, "ssbc_samples"));
  std::printf("ssbc samples per pixel: brute %.1f, hierarchical %.1f\n", bruteSamples / (size.x * size.y),
              hierSamples / (size.x * size.y));
  EXPECT_LT(hierSamples, 0.5 * bruteSamples);
}

// ssbc.cull skips the nodes whose geometry term cannot exceed b (SsbcMath.h): the compensation must not change at
// all, at one receiver per pixel and at ssbc.scale 2 (the upsample's own integrations), in the box (flat walls,
// creases) and inside the integrating sphere (curved: nodes with a normal spread; b below G everywhere, so little
// is culled there); and it must skip work in the box.
TEST_F(SsbcGpu, CullingChangesNoPixel) {
  struct Case {
    const char* scene;
    glm::ivec2 size;
    std::vector<std::string> settings;
    double maxSampleRatio;  // samples with culling / without
  };
  const std::vector<Case> cases = {
      {"cornell_spot.json", {64, 64}, {"vpl_sample.count=128", "ssbc.iterations=2"}, 0.6},
      {"cornell_spot.json", {64, 64}, {"vpl_sample.count=128", "ssbc.iterations=2", "ssbc.scale=2"}, 0.6},
      {"integrating_sphere.json", {40, 40},
       {"vpl_sample.count=128", "vpl_gather.visibility=none", "vpl_gather.bound=0.05", "ssbc.max_radius=64",
        "ssbc.iterations=2"}, 1.0},
  };
  for (const Case& k : cases) {
    const Scene scene = loadSceneFile(shippedScene(k.scene));
    auto render = [&](bool cull) {
      std::vector<std::string> settings = k.settings;
      settings.push_back(std::string("ssbc.cull=") + (cull ? "true" : "false"));
      Renderer renderer(scene, makeSettings(scene, k.size, settings));
      return renderLayers(renderer, scene.camera, {"compensation", "compensation_1", "compensation_2", "ssbc_samples"});
    };
    const LayeredImage on = render(true), off = render(false);
    const std::string what = std::string(k.scene) + (k.settings.size() > 2 ? ", " + k.settings.back() : "");
    for (const char* name : {"compensation_1", "compensation_2", "compensation"}) {
      const ImageLayer &a = layer(on, name), &b = layer(off, name);
      double worst = 0.0, peak = 0.0;
      for (size_t i = 0; i < a.data.size(); ++i) {
        ASSERT_TRUE(std::isfinite(a.data[i])) << what << " " << name;
        worst = std::max(worst, std::abs(double(a.data[i]) - b.data[i]));
        peak = std::max(peak, std::abs(double(b.data[i])));
      }
      EXPECT_GT(peak, 0.0) << what << " " << name << ": nothing compensated (the test would prove nothing)";
      EXPECT_LE(worst, 1e-6 * peak) << what << ": ssbc.cull changed " << name;
    }
    const double ratio = sumOf(layer(on, "ssbc_samples")) / sumOf(layer(off, "ssbc_samples"));
    std::printf("%s: patches evaluated with ssbc.cull / without: %.3f\n", what.c_str(), ratio);
    EXPECT_LE(ratio, k.maxSampleRatio) << what;
  }
}

TEST_F(SsbcGpu, ReplayingTheFirstIterationsPatchesChangesNoPixel) {
  // ssbc.replay: iterations 2 and 3 sum the patches recorded in iteration 1 instead of traversing again. The
  // same weights in the same order: every iteration's compensation within float rounding of traversing (measured:
  // bit-identical), with every receiver recorded, and with a pool too small for all of them (those left out
  // traverse again), at every pixel (scale 1) and at one receiver per 4×4 block (scale 4, the default).
  const Scene scene = loadSceneFile(shippedScene("cornell_spot.json"));
  struct Case {
    std::vector<std::string> settings;
    bool allRecorded;  // the pool holds every receiver
  };
  const std::vector<Case> cases = {
      {{"ssbc.scale=1", "ssbc.iterations=2"}, true},
      {{"ssbc.scale=4", "ssbc.iterations=3"}, true},
      {{"ssbc.scale=1", "ssbc.iterations=2", "ssbc.patch_pool_mib=1"}, false},
  };
  const glm::ivec2 size(96, 96);
  for (const Case& k : cases) {
    std::string what;
    for (const std::string& s : k.settings) what += s + " ";
    auto render = [&](bool replay, SsbcPass::PatchStats* stats) {
      std::vector<std::string> settings = k.settings;
      settings.push_back("vpl_sample.count=128");
      settings.push_back(std::string("ssbc.replay=") + (replay ? "true" : "false"));
      Renderer renderer(scene, makeSettings(scene, size, settings));
      LayeredImage image =
          renderLayers(renderer, scene.camera,
                       {"compensation", "compensation_1", "compensation_2", "ssbc_samples", "normal"});
      const auto* pass = dynamic_cast<const SsbcPass*>(renderer.findPass("ssbc"));
      EXPECT_NE(pass, nullptr);
      if (pass && stats) *stats = pass->patchStats();
      return image;
    };
    SsbcPass::PatchStats stats, off;
    const LayeredImage on = render(true, &stats), traversed = render(false, &off);
    EXPECT_EQ(off.recordedReceivers, 0u) << what << ": ssbc.replay=false recorded";
    // Receivers: one per pixel that sees a surface (a normal; scale 1) or per block; each records unless it has
    // more than ML_SSBC_PATCH_CAP patches (ssbc_samples R: iteration 1's patches, per pixel).
    const ImageLayer &samples = layer(on, "ssbc_samples"), &normal = layer(on, "normal");
    uint64_t covered = 0, overCap = 0;
    for (size_t p = 0; p < size_t(size.x) * size_t(size.y); ++p) {
      const float* n = &normal.data[p * normal.channelCount()];
      if (n[0] != 0.0f || n[1] != 0.0f || n[2] != 0.0f) ++covered;
      if (samples.data[p * samples.channelCount()] > float(ML_SSBC_PATCH_CAP)) ++overCap;
    }
    std::printf("ssbc.replay, %s: %llu receivers recorded, %llu patches (%.1f each), pool %llu of %llu entries "
                "reserved; %llu pixels covered, %llu above the cap\n",
                what.c_str(), (unsigned long long)stats.recordedReceivers, (unsigned long long)stats.recordedPatches,
                double(stats.recordedPatches) / double(std::max<uint64_t>(stats.recordedReceivers, 1)),
                (unsigned long long)stats.reservedEntries, (unsigned long long)stats.poolEntries,
                (unsigned long long)covered, (unsigned long long)overCap);
    EXPECT_GT(stats.recordedReceivers, 0u) << what << ": nothing was replayed (the test would prove nothing)";
    if (k.allRecorded && k.settings[0] == "ssbc.scale=1") {
      EXPECT_EQ(stats.recordedReceivers + overCap, covered) << what;
    }
    if (!k.allRecorded) {
      EXPECT_LT(stats.recordedReceivers + overCap, covered) << what << ": the small pool held every receiver";
      EXPECT_LE(stats.recordedReceivers * uint64_t(ML_SSBC_PATCH_CAP), stats.poolEntries) << what;
    }
    for (const char* name : {"compensation_1", "compensation_2", "compensation"}) {
      const ImageLayer &a = layer(on, name), &b = layer(traversed, name);
      double worst = 0.0, peak = 0.0;
      for (size_t i = 0; i < a.data.size(); ++i) {
        ASSERT_TRUE(std::isfinite(a.data[i])) << what << name;
        worst = std::max(worst, std::abs(double(a.data[i]) - b.data[i]));
        peak = std::max(peak, std::abs(double(b.data[i])));
      }
      EXPECT_GT(peak, 0.0) << what << name << ": nothing compensated";
      EXPECT_LE(worst, 1e-6 * peak) << what << ": ssbc.replay changed " << name;
    }
  }
}

TEST_F(SsbcGpu, LowResolutionReceiversAgreeWithEveryPixel) {
  // ssbc.scale 2 and 3 with the upsample's strict rules of before 2026-12-25 (every receiver on the pixel's
  // surface, values within 25 %, no band), and 4 with the program's defaults (a pixel within one pixel of another
  // surface integrates at itself, the others interpolate their receivers on their own surface), against scale 1
  // (same integrator, same frame otherwise): the compensation is smooth on each surface away from creases and
  // steep along them: the energy and most of the detail stay; no NaN. Scale 4 interpolates across 4 pixels: at
  // 96×96 a block is large in the room and the linear interpolation of the compensation's convex fall-off from a
  // crease overestimates it by ~5 % (+0.5 % at 256×256); measured below.
  const Scene scene = loadSceneFile(shippedScene("cornell_spot.json"));
  struct Case {
    int scale;
    glm::ivec2 size;
    std::vector<std::string> rules;
    double maxEnergyError, maxError;  // |energy ratio − 1| and relative L2 error against scale 1
  };
  const std::vector<std::string> strict = {"ssbc.scale_refine=0.25", "ssbc.scale_coverage=1", "ssbc.scale_band=0"};
  // Measured: scale 2 0.015, 3 0.077 (96×96, strict); 4: energy 1.052, error 0.15 (96×96), 1.007, 0.15 (256×256).
  const std::vector<Case> cases = {{2, {96, 96}, strict, 0.02, 0.03},
                                   {3, {96, 96}, strict, 0.02, 0.12},
                                   {4, {96, 96}, {}, 0.07, 0.2},
                                   {4, {256, 256}, {}, 0.02, 0.2}};
  auto render = [&](int scale, glm::ivec2 size, std::vector<std::string> rules) {
    for (const std::string& s : {std::string("vpl_sample.count=256"), std::string("ssbc.iterations=2"),
                                 "ssbc.scale=" + std::to_string(scale)})
      rules.push_back(s);
    Renderer renderer(scene, makeSettings(scene, size, rules));
    return renderLayers(renderer, scene.camera, {"compensation", "compensation_1", "compensation_2", "ssbc_samples"});
  };
  std::map<int, LayeredImage> full;
  for (const Case& k : cases) {
    if (!full.count(k.size.x)) full.emplace(k.size.x, render(1, k.size, {}));
    const LayeredImage low = render(k.scale, k.size, k.rules);
    for (const char* name : {"compensation_1", "compensation_2", "compensation", "ssbc_samples"})
      for (float v : layer(low, name).data) ASSERT_TRUE(std::isfinite(v)) << name;
    const std::string what = "scale " + std::to_string(k.scale) + " at " + std::to_string(k.size.x);
    for (const char* name : {"compensation_1", "compensation_2", "compensation"}) {
      const double ratio = sumOf(layer(low, name)) / sumOf(layer(full.at(k.size.x), name));
      const double error = relativeL2(layer(low, name), layer(full.at(k.size.x), name));
      std::printf("ssbc %s vs scale 1, %s: energy %.4f, relative L2 error %.4f\n", what.c_str(), name, ratio, error);
      // The second iteration alone carries a tenth of the energy and gathers the creases' peaks: looser.
      const double loose = std::string(name) == "compensation_2" ? 2.0 : 1.0;
      EXPECT_NEAR(ratio, 1.0, loose * k.maxEnergyError) << name << ", " << what;
      EXPECT_LT(error, loose * k.maxError) << name << ", " << what;
    }
    // ssbc_samples B: 1 where the pixel integrated at itself.
    const ImageLayer& stats = layer(low, "ssbc_samples");
    double own = 0.0;
    for (size_t i = 2; i < stats.data.size(); i += stats.channelCount()) own += stats.data[i];
    std::printf("ssbc %s: %.4f of the pixels integrated at themselves\n", what.c_str(),
                own / double(k.size.x * k.size.y));
  }
}

TEST_F(SsbcGpu, IntegratingSphereMovesTowardTheAnalyticIrradiance) {
  // On a sphere G = 1/(4R²) for every pair, so with b below it one iteration gives every visible pixel the same
  // ρ/π · (G − b) · Σ_visible dA_y L(y): the camera's share of the sphere bounds what can be restored.
  const Scene scene = loadSceneFile(shippedScene("integrating_sphere.json"));
  const glm::ivec2 size(40, 40);
  const double rho = 0.5, radius = 1.0, bound = 0.05, g = 1.0 / (4.0 * radius * radius);
  const double power = spotTotalPower(scene.lights[0]).x;
  const double analytic = rho * power / (4.0 * kPi * radius * radius) * (1.0 - std::pow(rho, 4)) / (1.0 - rho);
  for (const float fov : {70.0f, 150.0f}) {
    const Camera camera = makeCamera({0, 0, 0.3f}, {0, 0, -1}, {0, 1, 0}, fov);
    double previous = 0.0;
    for (int iterations = 0; iterations <= 3; ++iterations) {
      Renderer renderer(scene, makeSettings(scene, size, {"vpl_sample.count=512", "vpl_gather.visibility=none",
                                                          "vpl_gather.bound=0.05", "ssbc.max_radius=64",
                                                          "ssbc.iterations=" + std::to_string(iterations)}));
      const LayeredImage img =
          renderLayers(renderer, camera, {"direct", "indirect", "compensation", "compensation_1", "albedo"});
      int nc = 0;
      const std::vector<float> pos = readResourceTopDown(renderer, "gbuffer.position", &nc);
      const std::vector<float> nrm = readResourceTopDown(renderer, "gbuffer.normal", &nc);
      const double pixel = 2.0 * std::tan(glm::radians(double(fov)) / 2.0) / size.y;
      const glm::dvec3 eye(camera.position), forward(0, 0, -1);
      double e = 0.0, visibleArea = 0.0, areaRadiance = 0.0, comp1 = 0.0;
      for (int y = 0; y < size.y; ++y)
        for (int x = 0; x < size.x; ++x) {
          const size_t i = (size_t(y) * size.x + x) * 4;
          const double albedo = layer(img, "albedo").at(x, y, 0);
          const double l = layer(img, "indirect").at(x, y, 0) + layer(img, "compensation").at(x, y, 0);
          e += l * kPi / albedo;
          const glm::dvec3 p(pos[i], pos[i + 1], pos[i + 2]), n(nrm[i], nrm[i + 1], nrm[i + 2]);
          const glm::dvec3 ray = p - eye;
          const double t = glm::length(ray), cosAlpha = glm::dot(ray / t, forward);
          const double area = pixel * pixel * std::pow(cosAlpha, 3) * t * t / std::max(std::abs(glm::dot(n, ray / t)), 0.05);
          visibleArea += area;
          areaRadiance += area * (layer(img, "direct").at(x, y, 0) + layer(img, "indirect").at(x, y, 0));
          comp1 += layer(img, "compensation_1").at(x, y, 0);
        }
      e /= size.x * size.y;
      comp1 /= size.x * size.y;
      std::printf("integrating sphere, fov %.0f° (%.3f of the sphere seen), b = 0.05, %d iteration(s): mean E %.4f = "
                  "%.3f of the analytic %.4f\n",
                  double(fov), visibleArea / (4.0 * kPi * radius * radius), iterations, e, e / analytic, analytic);
      if (iterations == 1) {
        const double predicted = rho / kPi * (g - bound) * areaRadiance;
        std::printf("  first iteration: GPU %.5f, ρ/π (G − b) Σ dA L over the visible pixels %.5f\n", comp1, predicted);
        EXPECT_NEAR(comp1 / predicted, 1.0, 0.03);
      }
      if (iterations > 0) {
        EXPECT_GT(e, previous) << "each iteration adds energy";
      }
      EXPECT_LT(e, analytic * 1.01) << "never more than the analytic value";
      previous = e;
    }
  }
}

TEST_F(SsbcGpu, HardCasesStayFinite) {
  const Scene scene = loadSceneFile(shippedScene("cornell_spot.json"));
  for (const std::string extra : {"vpl_gather.bound=1e-6", "vpl_gather.bound=1e30", "ssbc.max_radius=1",
                                  "ssbc.max_radius=512", "ssbc.refine_ratio=0", "ssbc.refine_ratio=10"}) {
    SCOPED_TRACE(extra);
    Renderer renderer(scene, makeSettings(scene, {40, 32}, {"vpl_sample.count=64", "ssbc.iterations=4", extra}));
    const LayeredImage img = renderLayers(renderer, makeCamera({0, 0.05f, 0.9f}, {0, 0.0f, -1}, {0, 1, 0}, 90.0f));
    for (const ImageLayer& l : img.layers) EXPECT_EQ(countNonFinite(l), 0u) << l.name;
  }
  // Background pixels neither give nor receive: zero compensation where nothing was hit (the default camera
  // sees past the box's open front).
  {
    Renderer renderer(scene, makeSettings(scene, {48, 48}, {"vpl_sample.count=64", "ssbc.iterations=2"}));
    const LayeredImage img = renderLayers(renderer, scene.camera, {"compensation", "albedo"});
    int background = 0;
    for (int y = 0; y < 48; ++y)
      for (int x = 0; x < 48; ++x) {
        if (layer(img, "albedo").at(x, y, 3) != 0.0f) continue;
        ++background;
        EXPECT_EQ(layer(img, "compensation").at(x, y, 0), 0.0f) << x << "," << y;
      }
    EXPECT_GT(background, 0);
  }
  // b = inf or no iterations: no ssbc pass at all.
  Renderer none(scene, makeSettings(scene, {16, 16}, {"vpl_gather.bound=inf", "ssbc.iterations=2"}));
  const auto names = none.passNames();
  EXPECT_EQ(std::find(names.begin(), names.end(), "ssbc"), names.end());
}

}  // namespace
}  // namespace ml::gputest
