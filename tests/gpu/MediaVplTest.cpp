// Many lights in the medium on the GPU (engine/README.md, Formulas, Tests): media_vpl's bounded multiple
// scattering against a CPU quadrature of the same integral over the VPL list it read; bounded + residual =
// unbounded per pixel; media VPLs in the list; the hard cases of media II stay finite.
#include <cstdio>

#include "GpuTestUtil.h"
#include "passes/common/MediaMath.h"
#include "passes/common/VplSlots.h"
#include "scene/VdbLoader.h"
#include "shared/Vpl.h"

namespace ml::gputest {
namespace {

constexpr double kPi = 3.14159265358979323846;

class MediaVplGpu : public GpuTestWithDir {
 protected:
  // 20³ voxels of density 1 (0.02 m) centred on (0, 0.5, 0) in a floor + back wall scene, a spot above.
  Scene scene(double sigmaScale, double albedo = 0.8, double g = 0.3, const std::string& light = "") {
    const auto file = dir / "box.vdb";
    if (!std::filesystem::exists(file))
      writeVdbGrid(file, "density", {20, 20, 20}, std::vector<float>(8000, 1.0f), 0.02, {-0.19, 0.31, -0.19});
    const std::string spot = light.empty() ? R"({"type": "spot", "position": [0, 1.9, 0], "direction": [0, -1, 0],
                     "intensity": [4, 4, 4], "cutoff_angle_deg": 60, "beam_width_deg": 50})"
                                           : light;
    const std::string a = std::to_string(albedo);
    return loadSceneText(R"({"version": 1,
      "camera": {"position": [0, 0.5, 3], "target": [0, 0.5, 0], "up": [0, 1, 0], "fov_y_deg": 30},
      "materials": {"white": {"albedo": [0.5, 0.5, 0.5]}},
      "objects": [
        {"type": "quad", "material": "white", "size": [4, 4], "transform": {"rotate_deg": [1, 0, 0, -90]}},
        {"type": "quad", "material": "white", "size": [4, 4], "transform": {"translate": [0, 1, -1]}}],
      "lights": [)" + spot + R"(],
      "media": [{"vdb": ")" + file.string() + R"(", "sigma_t_scale": )" + std::to_string(sigmaScale) +
                         R"(, "albedo": [)" + a + "," + a + "," + a + R"(], "g": )" + std::to_string(g) + "}]}");
  }
};

std::vector<gpu::VplGpu> readSlots(const Renderer& renderer, int slots) {
  std::vector<gpu::VplGpu> v(static_cast<size_t>(slots));
  renderer.resources().getBuffer("vpl_sample.vpls").read(0, v.size() * sizeof(gpu::VplGpu), v.data());
  return v;
}

// Radiant intensity per unit flux of a slot toward unit w (glsl/common/vpl_light.glsl).
double slotIntensity(const gpu::VplGpu& v, const glm::dvec3& w, double g) {
  const glm::dvec3 n(v.normal);
  const double side = glm::dot(n, w);
  if (v.normal.w == 0.0f) return std::max(side, 0.0) / kPi;
  if (side < 0.0 || (side == 0.0 && v.normal.w < 0.0f)) return 0.0;
  return media::hgPhase(glm::dot(n * double(v.normal.w), w), g);
}

// ∫ T_cam σ_s Σ_i Φ_i I_i p(θ_x) τ min(1/d², b) dt along the ray (V = 1), fine midpoint quadrature.
double cpuMultiple(const Scene& s, const std::vector<gpu::VplGpu>& slots, const Ray& ray, double tEnd, double bound,
                   int steps) {
  const Medium& m = s.media.front();
  double sum = 0.0, tau = 0.0;
  const double h = tEnd / steps;
  for (int k = 0; k < steps; ++k) {
    const glm::dvec3 x = glm::dvec3(ray.origin) + (k + 0.5) * h * glm::dvec3(ray.direction);
    const double sigmaT = media::sigmaT(m, x);
    const double camT = std::exp(-(tau + 0.5 * sigmaT * h));
    tau += sigmaT * h;
    if (sigmaT <= 0.0) continue;
    double in = 0.0;
    for (const gpu::VplGpu& v : slots) {
      if (v.positionBounce.w == 0.0f) continue;
      const glm::dvec3 dv = glm::dvec3(v.positionBounce) - x;
      const double d2 = glm::dot(dv, dv);
      if (!(d2 > 1e-10)) continue;
      const glm::dvec3 wi = dv / std::sqrt(d2);
      const double intensity = slotIntensity(v, -wi, double(m.g));
      if (intensity <= 0.0) continue;
      const double kernel = bound < 0.0 ? 1.0 / d2 : std::min(1.0 / d2, bound);
      in += double(v.flux.x) * intensity * media::hgPhase(glm::dot(wi, glm::dvec3(ray.direction)), double(m.g)) *
            media::transmittance(m, x, glm::dvec3(v.positionBounce), 64) * kernel;
    }
    sum += camT * sigmaT * double(m.albedo.x) * in * h;
  }
  return sum;
}

std::vector<std::string> exactSettings(const std::string& bound, const std::string& transmittance) {
  return {"media_vpl.scale=1", "media_vpl.interleave=1", "media.jitter=false", "vpl_gather.visibility=none",
          "media.coarse_level=0", "media_vpl.step=1", "media.vpl_transmittance=" + transmittance,
          "vpl_sample.count=64", "vpl_sample.media_count=64", "media.vpl_transmittance_tile=64",
          "vpl_gather.bound=" + bound, "media_compensation.iterations=0"};
}

TEST_F(MediaVplGpu, MultipleScatteringMatchesQuadratureOverTheSameVpls) {
  const Scene s = scene(2.5);
  const glm::ivec2 size{40, 40};
  for (const char* transmittance : {"march", "atlas"})
  for (const char* bound : {"inf", "4"}) {
    const Settings settings = makeSettings(s, size, exactSettings(bound, transmittance));
    Renderer renderer(s, settings);
    const LayeredImage img = renderLayers(renderer, s.camera, {"media_multiple"});
    const std::vector<gpu::VplGpu> slots = readSlots(renderer, vplSlots(s, settings));
    int medium = 0;
    for (const gpu::VplGpu& v : slots) medium += v.normal.w > 0.0f ? 1 : 0;
    EXPECT_GT(medium, 5) << "media VPLs in the list";
    const ImageLayer& l = layer(img, "media_multiple");
    const std::vector<Triangle> tris = sceneTriangles(s);
    double worst = 0.0;
    int checked = 0;
    for (int y = 14; y <= 26; y += 4)
      for (int x = 14; x <= 26; x += 4) {
        const Ray r = cameraRay(s.camera, size, x, y);
        const Hit hit = closestHit(tris, glm::dvec3(r.origin), glm::dvec3(r.direction));
        const double cpu = cpuMultiple(s, slots, r, hit.valid() ? hit.t : 10.0, std::string(bound) == "inf" ? -1.0 : 4.0,
                                       1500);
        if (cpu <= 1e-6) continue;
        // Floor 1e-3 (the box's pixels hold 0.03-0.1): rays that only graze the grid's one-voxel fade at its faces
        // differ by a few % of almost nothing between 1-voxel steps and the fine quadrature.
        worst = std::max(worst, relativeError(l.at(x, y, 0), cpu, 1e-3));
        ++checked;
      }
    EXPECT_GT(checked, 8);
    // The GPU marches 1-voxel steps with the in-scattering at each step's middle; the VPLs' 1/d² varies within
    // a step (unbounded: 8 % next to a media VPL; bounded: 0.1 % inside the box, 2e-5 absolute outside).
    // The atlas interpolates τ between 64² directions per VPL: 4 % where the box's faces cut across them.
    const bool atlas = std::string(transmittance) == "atlas";
    EXPECT_LT(worst, std::string(bound) == "inf" ? 0.12 : atlas ? 0.06 : 0.03) << "b = " << bound << ", " << transmittance;
    std::printf("[ measure  ] media_multiple vs quadrature (b = %s, %s, %d media VPLs): worst relative error %.2e "
                "over %d pixels\n", bound, transmittance, medium, worst, checked);
  }
}

TEST_F(MediaVplGpu, BoundedPlusResidualIsUnboundedPerPixel) {
  const Scene s = scene(2.5);
  auto render = [&](const std::string& bound) {
    Renderer renderer(s, makeSettings(s, {32, 32}, {"vpl_gather.bound=" + bound, "vpl_sample.count=128"}));
    return renderLayers(renderer, s.camera, {"media_multiple", "media_residual"});
  };
  const LayeredImage b = render("4"), inf = render("inf");
  const ImageLayer &mb = layer(b, "media_multiple"), &rb = layer(b, "media_residual"), &mi = layer(inf, "media_multiple");
  double worst = 0.0, sumResidual = 0.0;
  for (size_t i = 0; i < mb.data.size(); ++i) {
    if (i % 4 == 3) continue;  // alpha
    const double sum = double(mb.data[i]) + double(rb.data[i]);
    worst = std::max(worst, std::abs(sum - double(mi.data[i])) / std::max(double(mi.data[i]), 1e-4));
    sumResidual += rb.data[i];
  }
  EXPECT_GT(sumResidual, 0.0) << "b = 4 clamps something in the box";
  EXPECT_LT(worst, 1e-4);
  std::printf("[ measure  ] media_multiple(4) + media_residual(4) vs media_multiple(inf): worst relative %.2e\n", worst);
}

TEST_F(MediaVplGpu, HardCasesStayFinite) {
  struct Case {
    std::string name;
    Scene s;
    std::vector<std::string> settings;
  };
  std::vector<Case> cases;
  cases.push_back({"g = 0.9", scene(2.5, 0.8, 0.9), {}});
  cases.push_back({"g = -0.9", scene(2.5, 0.8, -0.9), {}});
  cases.push_back({"albedo 1", scene(2.5, 1.0), {}});
  cases.push_back({"albedo 0", scene(2.5, 0.0), {}});
  cases.push_back({"b = 0", scene(2.5), {"vpl_gather.bound=0"}});
  cases.push_back({"b = inf", scene(2.5), {"vpl_gather.bound=inf"}});
  cases.push_back({"very dense (sigma_t 1e4)", scene(1e4), {}});
  cases.push_back({"empty medium", scene(0.0), {}});
  cases.push_back({"light inside the medium", scene(2.5, 0.8, 0.3, R"({"type": "spot", "position": [0, 0.5, 0],
                     "direction": [0, -1, 0.2], "intensity": [4, 4, 4], "cutoff_angle_deg": 70, "beam_width_deg": 50})"),
                   {}});
  cases.push_back({"average transmittance, one iteration", scene(2.5),
                   {"media_compensation.transmittance=average", "media_compensation.iterations=1"}});
  cases.push_back({"transmittance atlas, dense", scene(1e3), {"media.vpl_transmittance=atlas"}});
  cases.push_back({"transmittance atlas, light inside", scene(2.5, 0.8, 0.3, R"({"type": "spot", "position": [0, 0.5, 0],
                     "direction": [0, -1, 0.2], "intensity": [4, 4, 4], "cutoff_angle_deg": 70, "beam_width_deg": 50})"),
                   {"media.vpl_transmittance=atlas"}});
  cases.push_back({"full resolution, ism", scene(2.5),
                   {"media_vpl.scale=1", "media_vpl.interleave=1", "vpl_gather.visibility=ism"}});
  for (const Case& c : cases) {
    std::vector<std::string> settings = {"vpl_sample.count=64"};
    settings.insert(settings.end(), c.settings.begin(), c.settings.end());
    Renderer renderer(c.s, makeSettings(c.s, {24, 24}, settings));
    const LayeredImage img = renderLayers(renderer, c.s.camera);
    EXPECT_EQ(countNonFinite(img), 0u) << c.name;
    for (const char* name : {"media_multiple", "media_residual", "media_compensation"})
      for (float v : layer(img, name).data) ASSERT_GE(v, 0.0f) << c.name << " " << name;
  }
}

TEST_F(MediaVplGpu, CompensationRestoresWhatTheBoundRemoves) {
  // In the homogeneous box the compensated medium light at b = 4 is closer to the unclamped one than the clamped
  // one is (the unclamped VPL sum is the spiky but unbiased estimate of the same transport: 3.3 to 4.2 over VPL
  // counts 512 to 2048, where the compensated sum stays at 4.26-4.29; at 1024 VPLs they agree within 1 %).
  const Scene s = scene(2.5);
  auto sum = [&](const std::string& bound, int iterations) {
    Renderer renderer(s, makeSettings(s, {32, 32}, {"vpl_gather.bound=" + bound, "vpl_sample.count=1024",
                                                    "media_compensation.iterations=" + std::to_string(iterations)}));
    const LayeredImage img = renderLayers(renderer, s.camera, {"media_multiple", "media_compensation"});
    double total = 0.0;
    for (const char* name : {"media_multiple", "media_compensation"}) {
      const ImageLayer* l = img.find(name);
      if (l)
        for (size_t i = 0; i < l->data.size(); i += 4) total += l->data[i];
    }
    return total;
  };
  const double unclamped = sum("inf", 0), clamped = sum("4", 0), compensated = sum("4", 2);
  EXPECT_LT(clamped, unclamped);
  EXPECT_GT(compensated, clamped);
  EXPECT_LT(std::abs(compensated - unclamped), std::abs(clamped - unclamped));
  std::printf("[ measure  ] box medium light at b = 4: clamped %.4f, compensated %.4f, unclamped %.4f (ratios to "
              "unclamped %.3f, %.3f)\n", clamped, compensated, unclamped, clamped / unclamped, compensated / unclamped);
}

TEST_F(MediaVplGpu, SceneWithoutMediaHasNoWalkSlots) {
  const Scene s = loadSceneFile(shippedScene("cornell_spot.json"));
  const Settings settings = makeSettings(s, {16, 16});
  EXPECT_EQ(vplSlots(s, settings), settings.getInt("vpl_sample.count"));
  Renderer renderer(s, settings);
  for (const std::string& p : renderer.passNames()) EXPECT_TRUE(p != "media_vpl" && p != "media_compensation") << p;
}

}  // namespace
}  // namespace ml::gputest
