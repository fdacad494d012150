// Participating media on the GPU against closed forms and CPU quadrature (engine/README.md, Formulas, Tests):
// transmittance through a constant-density box is exp(−σ_t d); single scattering of a spot light in a homogeneous
// slab equals a 1D quadrature of ∫ T_cam σ_s p I f T_light / d² dt; AVSM and ray-marched shadows of the medium on a
// floor agree; the hard cases stay finite.
#include <cstdio>
#include <fstream>

#include "GpuTestUtil.h"
#include "passes/common/MediaMath.h"
#include "scene/SpotFalloff.h"
#include "scene/VdbLoader.h"

namespace ml::gputest {
namespace {

class MediaGpu : public GpuTestWithDir {
 protected:
  // A box of n³ voxels of density 1 at `voxel` m, its voxel centres from `origin`.
  std::string box(int n, double voxel, glm::dvec3 origin, const std::string& name = "box.vdb") {
    const auto file = dir / name;
    writeVdbGrid(file, "density", {n, n, n}, std::vector<float>(size_t(n) * n * n, 1.0f), voxel, origin);
    return file.string();
  }
  Scene sceneWith(const std::string& vdb, double sigmaScale, const std::string& extra = "",
                  const std::string& light = R"({"type": "spot", "position": [0, 1.9, 0], "direction": [0, -1, 0],
                     "intensity": [4, 4, 4], "cutoff_angle_deg": 60, "beam_width_deg": 50})",
                  const std::string& camera = R"({"position": [0, 0.5, 3], "target": [0, 0.5, 0], "up": [0, 1, 0],
                     "fov_y_deg": 30})") {
    const std::string json = R"({"version": 1, "camera": )" + camera + R"(,
      "materials": {"white": {"albedo": [0.5, 0.5, 0.5]}},
      "objects": [
        {"type": "quad", "material": "white", "size": [4, 4], "transform": {"rotate_deg": [1, 0, 0, -90]}},
        {"type": "quad", "material": "white", "size": [4, 4], "transform": {"translate": [0, 1, -1]}})" +
                             extra + R"(],
      "lights": [)" + light + R"(],
      "media": [{"vdb": ")" + vdb + R"(", "sigma_t_scale": )" + std::to_string(sigmaScale) +
                             R"(, "albedo": [0.8, 0.8, 0.8], "g": 0.3}]})";
    return loadSceneText(json);
  }
};

// The camera ray through pixel (x, y).
Ray pixelRay(const Scene& s, glm::ivec2 size, int x, int y) { return cameraRay(s.camera, size, x, y); }

TEST_F(MediaGpu, ConstantBoxTransmittanceIsExpMinusSigmaTD) {
  // 20³ voxels of 0.02 m centred on (0, 0.5, 0): the box spans 0.4 m; σ_t = 2.5 /m. Optical depth along any ray
  // crossing two opposite faces inside the box: σ_t · 0.4 (the half-voxel fades at both faces cancel).
  const double voxel = 0.02, sigma = 2.5;
  const Scene scene = sceneWith(box(20, voxel, {-0.19, 0.31, -0.19}), sigma);
  const glm::ivec2 size{48, 48};
  for (const char* mode : {"raymarch", "avsm"}) {
    Renderer renderer(scene, makeSettings(scene, size, {std::string("media.transmittance=") + mode,
                                                        "vpl_gather.enabled=false", "media.step=0.25",
                                                        "media.jitter=false"}));
    const LayeredImage img = renderLayers(renderer, scene.camera, {"transmittance", "media_single", "combined"});
    const ImageLayer& t = layer(img, "transmittance");
    // Centre pixels: rays nearly along -z through the box (the camera is 3 m away; chord = 0.4 / cos α).
    double worst = 0.0;
    for (int y = 22; y <= 25; ++y)
      for (int x = 22; x <= 25; ++x) {
        const Ray r = pixelRay(scene, size, x, y);
        const double chord = 0.4 / std::abs(double(r.direction.z));
        const double expected = std::exp(-sigma * chord);
        worst = std::max(worst, std::abs(double(t.at(x, y, 0)) - expected) / expected);
      }
    EXPECT_LT(worst, 2e-3) << mode;
    std::printf("[ measure  ] box transmittance (%s): worst relative error %.2e (T = %.4f)\n", mode, worst,
                std::exp(-sigma * 0.4));
    // Outside the box: T = 1 exactly.
    EXPECT_EQ(t.at(2, 2, 0), 1.0f);
    EXPECT_EQ(countNonFinite(img), 0u);
  }
}

// Single scattering along one camera ray through a homogeneous medium: CPU quadrature of the integral with the
// engine's formulas (HG phase, spot falloff, transmittance to the light by marching the same grid).
double cpuSingleScattering(const Scene& scene, const Ray& ray, double tEnd, int steps) {
  const Medium& m = scene.media.front();
  const SpotLight& light = scene.lights.front();
  double sum = 0.0;
  const double h = tEnd / steps;
  double tau = 0.0;
  for (int i = 0; i < steps; ++i) {
    const glm::dvec3 x = glm::dvec3(ray.origin) + (i + 0.5) * h * glm::dvec3(ray.direction);
    const double sigmaT = media::sigmaT(m, x);
    const double camT = std::exp(-(tau + 0.5 * sigmaT * h));
    tau += sigmaT * h;
    if (sigmaT <= 0.0) continue;
    const glm::dvec3 fromLight = x - glm::dvec3(light.position);
    const double d2 = glm::dot(fromLight, fromLight);
    const glm::dvec3 w = fromLight / std::sqrt(d2);
    const double falloff = double(spotIntensityTowards(light, glm::vec3(x)).x / light.intensity.x);
    const double lightT = media::transmittance(m, glm::dvec3(light.position), x, 400);
    const double phase = media::hgPhase(glm::dot(w, -glm::dvec3(ray.direction)), double(m.g));
    sum += camT * sigmaT * double(m.albedo.x) * phase * double(light.intensity.x) * falloff * lightT / d2 * h;
  }
  return sum;
}

TEST_F(MediaGpu, SingleScatteringInAHomogeneousSlabMatchesQuadrature) {
  const double voxel = 0.02, sigma = 1.5;
  const Scene scene = sceneWith(box(20, voxel, {-0.19, 0.31, -0.19}), sigma);
  const glm::ivec2 size{48, 48};
  for (const char* mode : {"raymarch", "avsm"}) {
    Renderer renderer(scene, makeSettings(scene, size, {std::string("media.transmittance=") + mode,
                                                        "vpl_gather.enabled=false", "media.step=0.25",
                                                        "media.jitter=false", "avsm.nodes=16", "avsm.step=0.25"}));
    const LayeredImage img = renderLayers(renderer, scene.camera, {"media_single"});
    const ImageLayer& l = layer(img, "media_single");
    const std::vector<Triangle> tris = sceneTriangles(scene);
    double worst = 0.0;
    int checked = 0;
    for (int y = 18; y <= 29; y += 3)
      for (int x = 18; x <= 29; x += 3) {
        const Ray r = pixelRay(scene, size, x, y);
        const Hit hit = closestHit(tris, glm::dvec3(r.origin), glm::dvec3(r.direction));
        const double cpu = cpuSingleScattering(scene, r, hit.valid() ? hit.t : 10.0, 4000);
        if (cpu <= 0.0) continue;
        worst = std::max(worst, relativeError(l.at(x, y, 0), cpu, 1e-6));
        ++checked;
      }
    EXPECT_GT(checked, 10);
    EXPECT_LT(worst, 0.02) << mode;
    std::printf("[ measure  ] slab single scattering (%s): worst relative error %.2e over %d pixels\n", mode, worst,
                checked);
  }
}

TEST_F(MediaGpu, AvsmShadowOnTheFloorAgreesWithRayMarching) {
  const Scene scene = sceneWith(box(24, 0.02, {-0.23, 0.5, -0.23}), 3.0);
  const glm::ivec2 size{64, 64};
  auto direct = [&](const std::vector<std::string>& o) {
    std::vector<std::string> s = {"vpl_gather.enabled=false", "media.jitter=false", "avsm.resolution=512"};
    s.insert(s.end(), o.begin(), o.end());
    Renderer renderer(scene, makeSettings(scene, size, s));
    const auto names = renderer.passNames();
    const bool avsmRuns = std::find(names.begin(), names.end(), "avsm") != names.end();
    EXPECT_EQ(avsmRuns, std::find(s.begin(), s.end(), "media.transmittance=avsm") != s.end());
    return layer(renderLayers(renderer, scene.camera, {"direct"}), "direct");
  };
  const ImageLayer march = direct({"media.transmittance=raymarch", "media.step=0.25"});
  for (int nodes : {4, 8, 16}) {
    const ImageLayer avsm = direct({"media.transmittance=avsm", "avsm.nodes=" + std::to_string(nodes), "avsm.step=0.25"});
    double sumA = 0.0, sumM = 0.0, worst = 0.0;
    for (size_t i = 0; i < march.data.size(); i += 4) {
      sumA += avsm.data[i];
      sumM += march.data[i];
      worst = std::max(worst, std::abs(double(avsm.data[i]) - march.data[i]));
    }
    const double peak = *std::max_element(march.data.begin(), march.data.end());
    EXPECT_NEAR(sumA / sumM, 1.0, 5e-3) << nodes << " nodes";
    EXPECT_LT(worst / peak, nodes == 4 ? 0.1 : 0.03) << nodes << " nodes";
    std::printf("[ measure  ] AVSM %2d nodes vs ray marching: direct energy %.5f, worst |diff| / peak %.2e\n", nodes,
                sumA / sumM, worst / peak);
  }
  // The shadow is there: the floor under the box is darker than with no medium.
  const Scene clear = sceneWith(box(24, 0.02, {-0.23, 0.5, -0.23}), 0.0);
  Renderer renderer(clear, makeSettings(clear, size, {"vpl_gather.enabled=false"}));
  const ImageLayer lit = layer(renderLayers(renderer, clear.camera, {"direct"}), "direct");
  double sumLit = 0.0, sumShadowed = 0.0;
  for (size_t i = 0; i < lit.data.size(); i += 4) {
    sumLit += lit.data[i];
    sumShadowed += march.data[i];
  }
  EXPECT_LT(sumShadowed, 0.97 * sumLit);
}

TEST_F(MediaGpu, HardCasesStayFinite) {
  const std::string b = box(16, 0.02, {-0.15, 0.35, -0.15});
  const std::string oneVoxel = (dir / "one.vdb").string();
  writeVdbGrid(oneVoxel, "density", {1, 1, 1}, {3.0f}, 0.05, {0.0, 0.5, 0.0});
  // A grid whose box reaches through the back wall (z = -1) and the floor.
  const std::string touching = box(30, 0.02, {-0.3, -0.1, -1.2}, "touching.vdb");
  struct Case {
    const char* name;
    Scene scene;
  };
  std::vector<Case> cases;
  cases.push_back({"zero density", sceneWith(b, 0.0)});
  cases.push_back({"sigma_t 1000 (opaque)", sceneWith(b, 1000.0)});
  cases.push_back({"camera inside the medium",
                   sceneWith(b, 5.0, "", R"({"type": "spot", "position": [0, 1.9, 0], "direction": [0, -1, 0],
                     "intensity": [4, 4, 4], "cutoff_angle_deg": 60, "beam_width_deg": 50})",
                             R"({"position": [0, 0.5, 0.05], "target": [0, 0.5, -1], "up": [0, 1, 0], "fov_y_deg": 60})")});
  cases.push_back({"light inside the medium", sceneWith(b, 5.0, "", R"({"type": "spot", "position": [0, 0.5, 0],
                     "direction": [0, -1, 0.2], "intensity": [4, 4, 4], "cutoff_angle_deg": 70, "beam_width_deg": 50})")});
  cases.push_back({"light behind the camera", sceneWith(b, 5.0, "", R"({"type": "spot", "position": [0, 0.6, 4],
                     "direction": [0, 0, -1], "intensity": [40, 40, 40], "cutoff_angle_deg": 30, "beam_width_deg": 20})")});
  cases.push_back({"one-voxel grid", sceneWith(oneVoxel, 5.0)});
  cases.push_back({"grid touching a wall", sceneWith(touching, 5.0)});
  for (const Case& c : cases) {
    for (const char* mode : {"avsm", "raymarch"}) {
      Renderer renderer(c.scene, makeSettings(c.scene, {32, 32}, {std::string("media.transmittance=") + mode,
                                                                  "vpl_sample.count=32"}));
      const LayeredImage img = renderLayers(renderer, c.scene.camera);
      EXPECT_EQ(countNonFinite(img), 0u) << c.name << " (" << mode << ")";
      const ImageLayer& t = layer(img, "transmittance");
      for (float v : t.data) {
        ASSERT_GE(v, 0.0f) << c.name;
        ASSERT_LE(v, 1.0f) << c.name;
      }
    }
  }
}

TEST_F(MediaGpu, CameraTransmittanceDoesNotDependOnTheShadowMode) {
  // T_cam is the camera march alone: the same under AVSM and ray-marched shadows, unless a driver cut the march
  // short (llvmpipe's 65535 loop iterations per invocation, engine/gl/DriverQuirks.h).
  if (!std::filesystem::is_directory(ML_ASSETS_DIR)) GTEST_SKIP() << "no assets at " << ML_ASSETS_DIR;
  const Scene scene = loadSceneFile(shippedScene("cornell_smoke.json"));
  auto render = [&](const char* mode) {
    Renderer renderer(scene, makeSettings(scene, {48, 48}, {std::string("media.transmittance=") + mode,
                                                            "vpl_gather.enabled=false"}));
    return renderLayers(renderer, scene.camera, {"transmittance", "media_single"});
  };
  const LayeredImage a = render("avsm"), m = render("raymarch");
  double worst = 0.0, sumA = 0.0, sumM = 0.0;
  for (size_t i = 0; i < layer(a, "transmittance").data.size(); ++i)
    worst = std::max(worst, double(std::abs(layer(a, "transmittance").data[i] - layer(m, "transmittance").data[i])));
  for (size_t i = 0; i < layer(a, "media_single").data.size(); i += 4) {
    sumA += layer(a, "media_single").data[i];
    sumM += layer(m, "media_single").data[i];
  }
  EXPECT_LT(worst, 1e-6);
  EXPECT_GT(sumM, 0.0);
  EXPECT_NEAR(sumA / sumM, 1.0, 0.05) << "AVSM and ray-marched single scattering";
  std::printf("[ measure  ] cornell_smoke 48²: T_cam worst |avsm - raymarch| %.2e, single scattering avsm / raymarch "
              "%.4f\n", worst, sumA / sumM);
}

TEST_F(MediaGpu, SceneWithoutMediaBuildsNoMediaPass) {
  const Scene scene = loadSceneFile(shippedScene("cornell_spot.json"));
  Renderer renderer(scene, makeSettings(scene, {16, 16}));
  for (const std::string& p : renderer.passNames())
    EXPECT_TRUE(p.rfind("media", 0) != 0 && p != "avsm") << p << " in a scene without media";
}

}  // namespace
}  // namespace ml::gputest
