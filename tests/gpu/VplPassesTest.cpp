// rsm, vpl_sample, shadow_exact and vpl_gather vs CPU evaluations of the same formulas (DESIGN.md §3, §6):
// RSM texels and their total flux, the GPU sampler against its CPU twin, and gathered irradiance from VPLs.
#include "GpuTestUtil.h"
#include "passes/common/ManyLightMath.h"
#include "scene/SpotFalloff.h"
#include "shared/Lights.h"
#include "shared/Vpl.h"

namespace ml::gputest {
namespace {

class VplPassesGpu : public GpuTest {};

constexpr double kPi = 3.14159265358979323846;

std::vector<gpu::VplGpu> readVpls(const Renderer& renderer, int count) {
  std::vector<gpu::VplGpu> v(static_cast<size_t>(count));
  renderer.resources().getBuffer("vpl_sample.vpls").read(0, v.size() * sizeof(gpu::VplGpu), v.data());
  return v;
}

// A spot light 1 m above a 200 m floor of albedo 0.5: the RSM frustum sees nothing but floor.
std::string floorSceneJson(double albedo, const std::string& extraRender = "") {
  return R"({"version": 1,
    "camera": {"position": [0, 3, 3], "target": [0, 0, 0], "up": [0, 1, 0], "fov_y_deg": 40},
    "materials": {"floor": {"albedo": [)" +
         std::to_string(albedo) + "," + std::to_string(albedo) + "," + std::to_string(albedo) + R"(]}},
    "objects": [{"type": "quad", "material": "floor", "size": [200, 200],
                 "transform": {"rotate_deg": [1, 0, 0, -90]}}],
    "lights": [{"type": "spot", "position": [0, 1, 0], "direction": [0, -1, 0], "intensity": [2, 3, 4],
                "cutoff_angle_deg": 40, "beam_width_deg": 25}],
    "render": {)" + extraRender + R"("size": [32, 32]}})";
}

TEST_F(VplPassesGpu, RsmFluxSumsToAlbedoTimesSpotPower) {
  const Scene scene = loadSceneText(floorSceneJson(0.5));
  Renderer renderer(scene, makeSettings(scene, {32, 32}, {"rsm.resolution=256"}));
  renderer.render(scene.camera, 0, 0.0);
  const gl::Texture& flux = renderer.resources().get("rsm.flux");
  const std::vector<float> texels = flux.readFloats(0);
  glm::dvec3 sum(0.0);
  for (size_t i = 0; i < texels.size(); i += 4) sum += glm::dvec3(texels[i], texels[i + 1], texels[i + 2]);
  const glm::dvec3 expected = 0.5 * glm::dvec3(spotTotalPower(scene.lights[0]));
  for (int c = 0; c < 3; ++c) EXPECT_NEAR(sum[c] / expected[c], 1.0, 2e-3) << "channel " << c;
}

TEST_F(VplPassesGpu, RsmTexelsMatchTheClosedForm) {
  const Scene scene = loadSceneText(floorSceneJson(0.5));
  const int res = 64;
  Renderer renderer(scene, makeSettings(scene, {32, 32}, {"rsm.resolution=" + std::to_string(res)}));
  renderer.render(scene.camera, 0, 0.0);
  const std::vector<float> flux = renderer.resources().get("rsm.flux").readFloats(0);
  const std::vector<float> pos = renderer.resources().get("rsm.position").readFloats(0);
  const std::vector<float> nrm = renderer.resources().get("rsm.normal").readFloats(0);
  const SpotLight& light = scene.lights[0];
  const double tanHalf = std::tan(glm::radians(double(light.cutoffAngleDeg)) * ML_SPOT_SHADOW_FOV_MARGIN);
  double worst = 0.0;
  int checked = 0;
  for (int j = 0; j < res; ++j) {
    for (int i = 0; i < res; ++i) {
      const size_t t = (size_t(j) * res + i) * 4;
      ASSERT_EQ(pos[t + 3], 1.0f);
      EXPECT_NEAR(pos[t + 1], 0.0, 1e-5);
      EXPECT_NEAR(nrm[t + 1], 1.0, 1e-5) << "normal faces the light";
      const glm::vec3 p(pos[t], pos[t + 1], pos[t + 2]);
      const double omega = manylight::perspectiveTexelSolidAngle(i, j, res, tanHalf);
      EXPECT_NEAR(flux[t + 3] / omega, 1.0, 1e-4);
      const glm::dvec3 expected = 0.5 * glm::dvec3(spotIntensityTowards(light, p)) * omega;
      if (expected.x < 1e-3 * double(light.intensity.x) * omega) continue;  // the falloff's edge
      worst = std::max(worst, relativeError(flux[t], expected.x, 1e-12));
      ++checked;
    }
  }
  EXPECT_GT(checked, res * res / 3);
  EXPECT_LT(worst, 2e-3) << "worst relative error of Φ_p over " << checked << " lit texels";
}

TEST_F(VplPassesGpu, SamplerMatchesItsCpuTwin) {
  for (const std::string strategy : {"importance", "uniform"}) {
    const Scene scene = loadSceneText(floorSceneJson(0.5));
    const int count = 500;
    Renderer renderer(scene, makeSettings(scene, {32, 32},
                                          {"rsm.resolution=48", "vpl_sample.count=" + std::to_string(count),
                                           "vpl_sample.strategy=" + strategy, "vpl_sample.seed=7",
                                           "vpl_gather.visibility=none"}));
    renderer.render(scene.camera, 0, 0.0);
    const int res = 48;
    const std::vector<float> flux = renderer.resources().get("rsm.flux").readFloats(0);
    std::vector<double> weights(size_t(res) * res);
    for (size_t i = 0; i < weights.size(); ++i) {
      const double r = flux[i * 4], g = flux[i * 4 + 1], b = flux[i * 4 + 2];
      weights[i] = strategy == "uniform" ? (r > 0 || g > 0 || b > 0 ? 1.0 : 0.0) : (r + g + b) / 3.0;
    }
    const std::vector<manylight::WeightPyramid> layers = {manylight::WeightPyramid::build(weights, res, res)};
    const manylight::BounceRandom random = manylight::bounceRandom(7, 1);
    const std::vector<gpu::VplGpu> vpls = readVpls(renderer, count);
    int same = 0;
    double worstFlux = 0.0;
    glm::dvec3 total(0.0);
    for (int i = 0; i < count; ++i) {
      const manylight::SampledTexel s =
          manylight::sampleTexel(layers, manylight::shiftedHammersley(uint32_t(i), uint32_t(count), random.shift), count);
      ASSERT_GE(s.layer, 0);
      const int index = s.texel.y * res + s.texel.x;
      total += glm::dvec3(vpls[size_t(i)].flux);
      EXPECT_EQ(vpls[size_t(i)].positionBounce.w, 1.0f);
      if (int(vpls[size_t(i)].flux.w) != index) continue;
      ++same;
      const double expected = flux[size_t(index) * 4] * s.fluxScale;
      worstFlux = std::max(worstFlux, relativeError(vpls[size_t(i)].flux.x, expected, 1e-12));
    }
    EXPECT_GE(same, count * 99 / 100) << strategy << ": texels chosen as on the CPU";
    EXPECT_LT(worstFlux, 1e-4) << strategy;
    if (strategy == "importance") {
      // Importance by mean flux: every VPL carries the same mean flux, W / N.
      double w = 0.0;
      for (double x : weights) w += x;
      for (int i = 0; i < count; ++i) {
        const auto& f = vpls[size_t(i)].flux;
        EXPECT_NEAR((f.x + f.y + f.z) / 3.0, w / count, 1e-4 * w / count);
      }
    }
  }
}

// Direction of texel (i, j) centre of hemicube face f in the VPL frame (glsl/common/vpl_shadow.glsl inverted).
glm::dvec3 hemicubeTexelDirection(int face, int i, int j, int res) {
  const double a = (i + 0.5) / res * 2.0 - 1.0, b = (j + 0.5) / res * 2.0 - 1.0;
  switch (face) {
    case 0: return glm::normalize(glm::dvec3(a, b, 1.0));
    case 1: return glm::normalize(glm::dvec3(1.0, a, b));
    case 2: return glm::normalize(glm::dvec3(-1.0, a, b));
    case 3: return glm::normalize(glm::dvec3(a, 1.0, b));
    default: return glm::normalize(glm::dvec3(a, -1.0, b));
  }
}

TEST_F(VplPassesGpu, ShadowAtlasHoldsRayCastDistances) {
  const Scene scene = loadSceneFile(shippedScene("cornell_spot.json"));
  const int count = 64, res = 16;
  Renderer renderer(scene, makeSettings(scene, {32, 32},
                                        {"vpl_sample.count=" + std::to_string(count),
                                         "shadow_exact.resolution=" + std::to_string(res)}));
  renderer.render(scene.camera, 0, 0.0);
  const std::vector<gpu::VplGpu> vpls = readVpls(renderer, count);
  const gl::Texture& atlas = renderer.resources().get("shadow_exact.atlas");
  const std::vector<float> depth = atlas.readFloats();
  const int columns = atlas.width() / res;
  const double far = 2.0 * double(scene.bounds().radius());
  const std::vector<Triangle> tris = sceneTriangles(scene);
  int agree = 0, total = 0;
  for (int v = 0; v < count; ++v) {
    const glm::dvec3 y(vpls[size_t(v)].positionBounce), n(vpls[size_t(v)].normal);
    ASSERT_EQ(vpls[size_t(v)].positionBounce.w, 1.0f);
    glm::dvec3 t, b;
    manylight::orthonormalFrame(n, t, b);
    for (int f = 0; f < ML_VPL_SHADOW_FACES; ++f) {
      const int tile = v * ML_VPL_SHADOW_FACES + f;
      const glm::ivec2 origin(tile % columns * res, tile / columns * res);
      for (int j = 0; j < res; ++j)
        for (int i = 0; i < res; ++i) {
          const glm::dvec3 l = hemicubeTexelDirection(f, i, j, res);
          if (l.z < 0.05) continue;  // below (or grazing) the VPL's surface
          const glm::dvec3 d = t * l.x + b * l.y + n * l.z;
          const Hit hit = closestHit(tris, y + d * 1e-4, d);
          const double stored = depth[size_t(origin.y + j) * atlas.width() + origin.x + i] * far;
          const double expected = hit.valid() ? hit.t + 1e-4 : far;
          ++total;
          if (std::abs(stored - std::min(expected, far)) < 0.01 * std::min(expected, far) + 1e-3) ++agree;
        }
    }
  }
  std::printf("shadow_exact atlas: %d of %d texels (%.2f %%) within 1 %% of the ray-cast distance\n", agree, total,
              100.0 * agree / total);
  // Texels on an occluder's silhouette see another surface than their centre ray.
  EXPECT_GT(double(agree) / total, 0.97) << agree << " of " << total << " texels within 1 % of the ray-cast distance";
}

}  // namespace
}  // namespace ml::gputest
