// rsm, vpl_sample, shadow_exact and vpl_gather vs CPU evaluations of the same formulas (engine/README.md: Formulas, Tests):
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

// The RSM of floorSceneJson(0.5) at 64² with every vertex normal set to `shading` (unit): each texel on the floor,
// with the floor's geometric normal (0, 1, 0), ω_p in its w and flux ρ I(ω) ω_p · cos θ_s / cos θ_g
// (glsl/common/shading_normal.glsl; 1 for flat shading), every value finite. Returns the worst relative flux error
// over the lit texels, how many were checked and the range of cos θ_s / cos θ_g over them.
struct RsmCheck {
  double worst = 0.0, minRatio = 1e9, maxRatio = 0.0;
  int checked = 0;
};
RsmCheck checkFloorRsm(const glm::vec3& shading) {
  Scene scene = loadSceneText(floorSceneJson(0.5));
  for (Mesh& mesh : scene.meshes) mesh.normals.assign(mesh.positions.size(), shading);
  const int res = 64;
  Renderer renderer(scene, makeSettings(scene, {32, 32}, {"rsm.resolution=" + std::to_string(res)}));
  renderer.render(scene.camera, 0, 0.0);
  const std::vector<float> flux = renderer.resources().get("rsm.flux").readFloats(0);
  const std::vector<float> pos = renderer.resources().get("rsm.position").readFloats(0);
  const std::vector<float> nrm = renderer.resources().get("rsm.normal").readFloats(0);
  const SpotLight& light = scene.lights[0];
  const double tanHalf = std::tan(glm::radians(double(light.cutoffAngleDeg)) * ML_SPOT_SHADOW_FOV_MARGIN);
  RsmCheck r;
  for (int j = 0; j < res; ++j) {
    for (int i = 0; i < res; ++i) {
      const size_t t = (size_t(j) * res + i) * 4;
      for (int c = 0; c < 4; ++c) EXPECT_TRUE(std::isfinite(flux[t + c]) && std::isfinite(nrm[t + c]));
      EXPECT_EQ(pos[t + 3], 1.0f);
      EXPECT_NEAR(pos[t + 1], 0.0, 1e-5);
      EXPECT_NEAR(nrm[t], 0.0, 1e-5) << "the geometric normal";
      EXPECT_NEAR(nrm[t + 1], 1.0, 1e-5) << "the geometric normal, facing the light";
      const glm::dvec3 p(pos[t], pos[t + 1], pos[t + 2]);
      const double omega = manylight::perspectiveTexelSolidAngle(i, j, res, tanHalf);
      EXPECT_NEAR(flux[t + 3] / omega, 1.0, 1e-4);
      const glm::dvec3 toLight = glm::normalize(glm::dvec3(light.position) - p);
      const double ratio = glm::dot(glm::dvec3(shading), toLight) / toLight.y;
      const glm::dvec3 expected = 0.5 * glm::dvec3(spotIntensityTowards(light, glm::vec3(p))) * omega * ratio;
      if (expected.x < 1e-3 * double(light.intensity.x) * omega) continue;  // the falloff's edge
      r.worst = std::max(r.worst, relativeError(flux[t], expected.x, 1e-12));
      r.minRatio = std::min(r.minRatio, ratio);
      r.maxRatio = std::max(r.maxRatio, ratio);
      ++r.checked;
    }
  }
  return r;
}

TEST_F(VplPassesGpu, RsmTexelsMatchTheClosedForm) {
  const RsmCheck r = checkFloorRsm(glm::vec3(0.0f, 1.0f, 0.0f));
  EXPECT_GT(r.checked, 64 * 64 / 3);
  EXPECT_LT(r.worst, 2e-3) << "worst relative error of Φ_p over " << r.checked << " lit texels";
}

TEST_F(VplPassesGpu, RsmTexelsOnTiltedShadingNormalsTakeTheGeometricNormal) {
  // The floor with every vertex normal tilted 26.6° toward +x: each texel's normal is the floor's (0, 1, 0) and its
  // flux ρ I(ω) ω_p · cos θ_s / cos θ_g, as a path tracer's Lambertian BSDF on the shading normal reflects.
  const RsmCheck r = checkFloorRsm(glm::normalize(glm::vec3(0.5f, 1.0f, 0.0f)));
  EXPECT_GT(r.checked, 64 * 64 / 3);
  EXPECT_LT(r.minRatio, 0.8) << "the test spans ratios on both sides of 1";
  EXPECT_GT(r.maxRatio, 1.1);
  EXPECT_LT(r.worst, 2e-3) << "worst relative error of Φ_p over " << r.checked << " lit texels";
}

TEST_F(VplPassesGpu, SamplerMatchesItsCpuTwin) {
  for (const std::string strategy : {"importance", "uniform"}) {
    const Scene scene = loadSceneText(floorSceneJson(0.5));
    const int count = 500;
    Renderer renderer(scene, makeSettings(scene, {32, 32},
                                          {"rsm.resolution=48", "vpl_sample.count=" + std::to_string(count),
                                           "vpl_sample.strategy=" + strategy, "vpl_sample.seed=7", "vpl_sample.bounces=1",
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
                                        {"vpl_sample.count=" + std::to_string(count), "vpl_sample.bounces=1",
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

// ---- vpl_gather -------------------------------------------------------------------------------------------

// One VPL: a spot light 0.5 m below a 4 cm reflector (albedo 0.8, facing down) sends everything onto it, so the
// single VPL (vpl_sample.count = 1) carries its whole reflected flux; the floor 1 m below it receives
// E(x) = Φ/π · min(G, b) with G = h²/d⁴ (both cosines h/d) and nothing from the spot itself.
std::string oneVplSceneJson() {
  return R"({"version": 1,
    "camera": {"position": [0, 2.5, 0.01], "target": [0, 0, 0], "up": [0, 0, -1], "fov_y_deg": 60},
    "materials": {"floor": {"albedo": [0.6, 0.6, 0.6]}, "mirror": {"albedo": [0.8, 0.8, 0.8]}},
    "objects": [
      {"type": "quad", "material": "floor", "size": [4, 4], "transform": {"rotate_deg": [1, 0, 0, -90]}},
      {"type": "quad", "material": "mirror", "size": [0.04, 0.04],
       "transform": {"translate": [0, 1, 0], "rotate_deg": [1, 0, 0, 90]}}],
    "lights": [{"type": "spot", "position": [0, 0.5, 0], "direction": [0, 1, 0], "intensity": [10, 10, 10],
                "cutoff_angle_deg": 1.5, "beam_width_deg": 1}]})";
}

struct FloorPixel {
  int x = 0, y = 0;
  glm::dvec3 position{0.0};
};

// Pixels of the floor (position.y == 0) from the G-buffer, in image order.
std::vector<FloorPixel> floorPixels(const Renderer& renderer) {
  int nc = 0;
  const std::vector<float> pos = readResourceTopDown(renderer, "gbuffer.position", &nc);
  const int w = renderer.size().x, h = renderer.size().y;
  std::vector<FloorPixel> out;
  for (int y = 0; y < h; ++y)
    for (int x = 0; x < w; ++x) {
      const size_t i = (size_t(y) * w + x) * 4;
      if (pos[i + 3] == 0.0f || std::abs(pos[i + 1]) > 1e-6f) continue;
      out.push_back({x, y, {pos[i], pos[i + 1], pos[i + 2]}});
    }
  return out;
}

TEST_F(VplPassesGpu, OneVplOverAFloorMatchesTheClosedForm) {
  const Scene scene = loadSceneText(oneVplSceneJson());
  const glm::ivec2 size(64, 64);
  for (const std::string bound : {"inf", "0.5", "2"}) {
    Renderer renderer(scene, makeSettings(scene, size, {"vpl_sample.count=1", "vpl_sample.bounces=1", "vpl_gather.bound=" + bound,
                                                        "vpl_gather.visibility=exact"}));
    const LayeredImage img = renderLayers(renderer, scene.camera, {"indirect", "residual", "direct"});
    const gpu::VplGpu vpl = readVpls(renderer, 1)[0];
    const glm::dvec3 y(vpl.positionBounce);
    EXPECT_NEAR(y.y, 1.0, 1e-5);
    EXPECT_NEAR(double(vpl.normal.y), -1.0, 1e-6);
    const double flux = vpl.flux.x;
    EXPECT_NEAR(flux / (0.8 * double(spotTotalPower(scene.lights[0]).x)), 1.0, 3e-3) << "all power reflected";
    const double b = bound == "inf" ? std::numeric_limits<double>::infinity() : std::stod(bound);
    double worst = 0.0, worstResidual = 0.0;
    const auto pixels = floorPixels(renderer);
    ASSERT_GT(pixels.size(), size_t(size.x * size.y / 2));
    for (const FloorPixel& p : pixels) {
      const glm::dvec3 d = y - p.position;
      const double h = d.y, d2 = glm::dot(d, d);
      const double g = h * h / (d2 * d2);
      const double expected = 0.6 / kPi * flux / kPi * std::min(g, b);
      const double expectedResidual = 0.6 / kPi * flux / kPi * std::max(g - b, 0.0);
      const double got = layer(img, "indirect").at(p.x, p.y, 0), gotResidual = layer(img, "residual").at(p.x, p.y, 0);
      worst = std::max(worst, relativeError(got, expected, 1e-9));
      worstResidual = std::max(worstResidual, std::abs(gotResidual - expectedResidual) / (0.6 / kPi * flux / kPi * g));
      EXPECT_EQ(layer(img, "direct").at(p.x, p.y, 0), 0.0f) << "the spot light only reaches the reflector";
    }
    std::printf("one VPL, b = %s: worst relative error of the floor's indirect radiance %.2e, of the residual %.2e\n",
                bound.c_str(), worst, worstResidual);
    EXPECT_LT(worst, 2e-3) << "b = " << bound;  // RGBA16F albedo in the G-buffer
    EXPECT_LT(worstResidual, 2e-3) << "b = " << bound;
  }
}

// CPU gather at every covered pixel with the VPLs the GPU chose: Σ Φ_i/π · min(G, b) · V, V by ray casting.
struct CpuGather {
  std::vector<glm::dvec3> irradiance;  // per pixel, image order (before ρ/π)
  std::vector<bool> covered;
};
CpuGather cpuGather(const Renderer& renderer, const Scene& scene, const std::vector<gpu::VplGpu>& vpls, double bound,
                    bool visibility) {
  int nc = 0;
  const std::vector<float> pos = readResourceTopDown(renderer, "gbuffer.position", &nc);
  const std::vector<float> nrm = readResourceTopDown(renderer, "gbuffer.normal", &nc);
  const std::vector<Triangle> tris = sceneTriangles(scene);
  const size_t n = pos.size() / 4;
  CpuGather out{std::vector<glm::dvec3>(n, glm::dvec3(0.0)), std::vector<bool>(n, false)};
  for (size_t i = 0; i < n; ++i) {
    if (pos[i * 4 + 3] == 0.0f) continue;
    out.covered[i] = true;
    const glm::dvec3 x(pos[i * 4], pos[i * 4 + 1], pos[i * 4 + 2]), nx(nrm[i * 4], nrm[i * 4 + 1], nrm[i * 4 + 2]);
    for (const gpu::VplGpu& v : vpls) {
      if (v.positionBounce.w == 0.0f) continue;
      const glm::dvec3 y(v.positionBounce), ny(v.normal);
      const double g = manylight::geometryTerm(x, nx, y, ny);
      if (g <= 0.0) continue;
      if (visibility) {
        const glm::dvec3 d = y - x;
        const double dist = glm::length(d);
        if (occluded(tris, x, d / dist, 1e-3, dist - 1e-3)) continue;
      }
      out.irradiance[i] += glm::dvec3(v.flux) / kPi * manylight::boundedG(g, bound);
    }
  }
  return out;
}

TEST_F(VplPassesGpu, GatherMatchesACpuGatherOnTheCornellBox) {
  const Scene scene = loadSceneFile(shippedScene("cornell_spot.json"));
  const glm::ivec2 size(40, 40);
  const int count = 96;
  for (const std::string visibility : {"none", "exact"}) {
    Renderer renderer(scene, makeSettings(scene, size, {"vpl_sample.count=" + std::to_string(count), "vpl_gather.bound=4",
                                                        "vpl_gather.visibility=" + visibility,
                                                        "shadow_exact.resolution=64"}));
    const LayeredImage img = renderLayers(renderer, scene.camera, {"indirect", "albedo"});
    const std::vector<gpu::VplGpu> vpls = readVpls(renderer, count);
    const CpuGather cpu = cpuGather(renderer, scene, vpls, 4.0, visibility == "exact");
    double sumGpu = 0.0, sumCpu = 0.0, worst = 0.0;
    int pixels = 0, close = 0;
    for (int yy = 0; yy < size.y; ++yy)
      for (int xx = 0; xx < size.x; ++xx) {
        const size_t i = size_t(yy) * size.x + xx;
        if (!cpu.covered[i]) continue;
        const double albedo = layer(img, "albedo").at(xx, yy, 0);
        const double expected = albedo / kPi * cpu.irradiance[i].x;
        const double got = layer(img, "indirect").at(xx, yy, 0);
        sumGpu += got;
        sumCpu += expected;
        const double err = relativeError(got, expected, 1e-3 * albedo / kPi * double(vpls[0].flux.x));
        worst = std::max(worst, err);
        ++pixels;
        close += err < 0.05;
      }
    std::printf("gather vs CPU (%s visibility, %d VPLs): energy ratio %.5f, %d of %d pixels within 5 %%, worst %.3g\n",
                visibility.c_str(), count, sumGpu / sumCpu, close, pixels, worst);
    if (visibility == "none") {
      EXPECT_LT(worst, 2e-3);
    } else {
      // Shadow-map visibility differs from ray casting near contact edges and silhouettes (texel size, bias).
      EXPECT_NEAR(sumGpu / sumCpu, 1.0, 0.03);
      EXPECT_GT(double(close) / pixels, 0.85);
    }
  }
}

TEST_F(VplPassesGpu, BoundedPlusResidualIsTheUnboundedGather) {
  const Scene scene = loadSceneFile(shippedScene("cornell_spot.json"));
  const glm::ivec2 size(48, 48);
  auto render = [&](const std::string& bound, int k) {
    Renderer renderer(scene, makeSettings(scene, size, {"vpl_sample.count=256", "vpl_gather.bound=" + bound,
                                                        "vpl_gather.interleave=" + std::to_string(k)}));
    return renderLayers(renderer, scene.camera, {"indirect", "residual"});
  };
  for (int k : {1, 3}) {
    const LayeredImage full = render("inf", k);
    for (const std::string bound : {"0", "1", "16"}) {
      const LayeredImage part = render(bound, k);
      double worst = 0.0;
      for (size_t i = 0; i < layer(full, "indirect").data.size(); ++i) {
        if (i % 4 == 3) continue;  // alpha
        const double sum = double(layer(part, "indirect").data[i]) + layer(part, "residual").data[i];
        worst = std::max(worst, relativeError(sum, layer(full, "indirect").data[i], 1e-4));
      }
      EXPECT_LT(worst, 1e-4) << "k = " << k << ", b = " << bound;
      if (bound == "0") {
        for (float v : layer(part, "indirect").data) EXPECT_TRUE(v == 0.0f || v == 1.0f) << "b = 0 bounds to zero";
      }
    }
  }
}

TEST_F(VplPassesGpu, InterleavedSamplingKeepsTheEnergy) {
  const Scene scene = loadSceneFile(shippedScene("cornell_spot.json"));
  const glm::ivec2 size(96, 96);
  auto indirectSum = [&](int k) {
    Renderer renderer(scene, makeSettings(scene, size, {"vpl_sample.count=1024", "vpl_gather.interleave=" + std::to_string(k)}));
    const LayeredImage img = renderLayers(renderer, scene.camera, {"indirect"});
    double s = 0.0;
    const ImageLayer& l = layer(img, "indirect");
    for (int y = 0; y < l.height; ++y)
      for (int x = 0; x < l.width; ++x) s += l.at(x, y, 0) + l.at(x, y, 1) + l.at(x, y, 2);
    return s;
  };
  const double reference = indirectSum(1);
  for (int k : {2, 4}) {
    const double ratio = indirectSum(k) / reference;
    std::printf("interleave k = %d: indirect energy / k = 1: %.4f\n", k, ratio);
    EXPECT_NEAR(ratio, 1.0, 0.03) << "k = " << k;
  }
}

// ---- the integrating sphere (engine/README.md, Tests) ------------------------------------------------------------------

TEST_F(VplPassesGpu, IntegratingSphereIndirectIsUniformAndAnalytic) {
  const Scene scene = loadSceneFile(shippedScene("integrating_sphere.json"));
  const double rho = 0.5, radius = 1.0;
  const double power = spotTotalPower(scene.lights[0]).x;
  const glm::ivec2 size(48, 48);
  // Nothing inside a sphere occludes anything: visibility "none" is exact here (and spares 20k-triangle shadow
  // maps); ExactVisibilityDoesNotShadowTheSphere checks that the shadow maps agree.
  for (int bounces = 1; bounces <= 3; ++bounces) {
    Renderer renderer(scene, makeSettings(scene, size, {"vpl_sample.count=2048", "vpl_gather.bound=inf",
                                                        "vpl_gather.visibility=none",
                                                        "vpl_sample.bounces=" + std::to_string(bounces)}));
    const LayeredImage img = renderLayers(renderer, scene.camera, {"indirect", "albedo"});
    const double expected = rho * power / (4.0 * kPi * radius * radius) * (1.0 - std::pow(rho, bounces)) / (1.0 - rho);
    double sum = 0.0, lo = 1e30, hi = 0.0;
    int n = 0;
    for (int y = 0; y < size.y; ++y)
      for (int x = 0; x < size.x; ++x) {
        const double albedo = layer(img, "albedo").at(x, y, 0);
        if (albedo <= 0.0) continue;
        const double e = layer(img, "indirect").at(x, y, 0) * kPi / albedo;
        sum += e;
        lo = std::min(lo, e);
        hi = std::max(hi, e);
        ++n;
      }
    ASSERT_EQ(n, size.x * size.y) << "the camera sees only the sphere";
    const double mean = sum / n;
    std::printf("integrating sphere, %d bounce(s): mean E %.5f, analytic %.5f (ratio %.4f), min/max %.5f / %.5f\n",
                bounces, mean, expected, mean / expected, lo, hi);
    EXPECT_NEAR(mean / expected, 1.0, 0.01) << bounces << " bounces";
    EXPECT_LT((hi - lo) / mean, 0.02) << "uniform over the wall";
  }
  // With b below G = 1/(4R²) everywhere, the gather keeps b / G of the energy.
  Renderer clamped(scene, makeSettings(scene, size, {"vpl_sample.count=1024", "vpl_gather.bound=0.1",
                                                     "vpl_gather.visibility=none"}));
  Renderer unclamped(scene, makeSettings(scene, size, {"vpl_sample.count=1024", "vpl_gather.bound=inf",
                                                       "vpl_gather.visibility=none"}));
  const LayeredImage a = renderLayers(clamped, scene.camera, {"indirect", "residual"});
  const LayeredImage b = renderLayers(unclamped, scene.camera, {"indirect"});
  double kept = 0.0, all = 0.0;
  for (size_t i = 0; i < layer(a, "indirect").data.size(); i += 4) {
    kept += layer(a, "indirect").data[i];
    all += layer(b, "indirect").data[i];
  }
  std::printf("integrating sphere, b = 0.1 /m²: %.4f of the energy kept (G = 1/(4R²) = 0.25 gives 0.4)\n", kept / all);
  EXPECT_NEAR(kept / all, 0.1 / 0.25, 0.01);
}

TEST_F(VplPassesGpu, AutomaticTailOnlyWhereItsRatioRestsOnEnoughSources) {
  // The last bounce's flux (2 bounces in the integrating sphere) with vpl_sample.tail off, on and auto: on scales it
  // by 1/(1 − r), r = Φ_2/Φ_1 of the off frame; auto does so with 2048 VPLs (the previous bounce holds 1366, more
  // than vpl_sample.bounce_sources 64), not with 64 (43) nor with bounce_visibility ism.
  const Scene scene = loadSceneFile(shippedScene("integrating_sphere.json"));
  auto bounceFlux = [&](int count, const std::string& tail, const std::string& bounceVisibility) {
    Renderer renderer(scene, makeSettings(scene, {16, 16}, {"vpl_sample.count=" + std::to_string(count),
                                                            "vpl_sample.bounces=2", "vpl_gather.visibility=none",
                                                            "vpl_sample.tail=" + tail,
                                                            "vpl_sample.bounce_visibility=" + bounceVisibility}));
    renderer.render(scene.camera, 0, 0.0);
    const std::vector<int> counts = manylight::vplCountsPerBounce(count, 2);
    const std::vector<gpu::VplGpu> vpls = readVpls(renderer, count);
    glm::dvec2 flux(0.0);
    for (int i = 0; i < count; ++i) flux[i < counts[0] ? 0 : 1] += double(vpls[size_t(i)].flux.x);
    return flux;
  };
  for (const std::string visibility : {"exact", "ism"})
    for (int count : {64, 2048}) {
      const glm::dvec2 off = bounceFlux(count, "off", visibility), on = bounceFlux(count, "on", visibility),
                       automatic = bounceFlux(count, "auto", visibility);
      const double r = off.y / off.x;
      std::printf("bounce_visibility %s, %d VPLs: r = %.4f, bounce 2 off %.5f on %.5f auto %.5f W\n", visibility.c_str(),
                  count, r, off.y, on.y, automatic.y);
      EXPECT_EQ(on.x, off.x);
      EXPECT_NEAR(on.y / (off.y / (1.0 - r)), 1.0, 1e-4);
      const bool applies = count == 2048 && visibility == "exact";
      EXPECT_EQ(automatic.y, applies ? on.y : off.y) << visibility << ", " << count << " VPLs";
    }
}

TEST_F(VplPassesGpu, ShadingNormalsIntoTheSurfaceDoNotShadowIt) {
  // A floor and a wall facing it, the spot on the wall; nothing occludes anything, so exact visibility must give
  // what no visibility gives. The floor's vertex normals lean toward the wall and away from the camera, so the
  // two-sided rule turns them to point under the floor (and toward the wall, which still lights it): offset
  // along them every shadow lookup would start under the floor and see it (measured before the fix: 0.145 of the light).
  const std::string json = R"({"version": 1,
    "camera": {"position": [0, 3, -0.5], "target": [0, 0, 1.2], "up": [0, 1, 0], "fov_y_deg": 40},
    "materials": {"grey": {"albedo": [0.5, 0.5, 0.5]}},
    "objects": [
      {"type": "quad", "name": "floor", "material": "grey", "size": [4, 4], "transform": {"rotate_deg": [1, 0, 0, -90]}},
      {"type": "quad", "name": "wall", "material": "grey", "size": [4, 4], "transform": {"translate": [0, 2, -1]}}],
    "lights": [{"type": "spot", "position": [0, 1.5, 1.5], "direction": [0, 0, -1], "intensity": [5, 5, 5],
                "cutoff_angle_deg": 40, "beam_width_deg": 30}],
    "render": {"size": [32, 32]}})";
  Scene scene = loadSceneText(json);
  const glm::vec3 lean = glm::normalize(glm::vec3(0.0f, 0.3f, 0.95f));
  scene.meshes[0].normals.assign(scene.meshes[0].positions.size(), lean);
  double sums[2] = {0.0, 0.0};
  int into = 0;
  for (int k = 0; k < 2; ++k) {
    Renderer renderer(scene, makeSettings(scene, {32, 32}, {"vpl_sample.count=256", "vpl_sample.bounces=1",
                                                            "vpl_gather.bound=inf",
                                                            std::string("vpl_gather.visibility=") + (k ? "none" : "exact")}));
    const LayeredImage img = renderLayers(renderer, scene.camera, {"indirect", "normal"});
    const auto pixels = floorPixels(renderer);
    ASSERT_GT(pixels.size(), size_t(32 * 32 / 2));
    into = 0;
    for (const FloorPixel& p : pixels) {
      into += layer(img, "normal").at(p.x, p.y, 1) < 0.0;
      sums[k] += layer(img, "indirect").at(p.x, p.y, 0);
    }
  }
  const double sumExact = sums[0], sumNone = sums[1];
  std::printf("floor with normals into it: %d pixels, exact / no visibility = %.4f\n", into, sumExact / sumNone);
  ASSERT_GT(into, 200) << "the floor's shading normals point under it";
  ASSERT_GT(sumNone, 0.0);
  EXPECT_GT(sumExact / sumNone, 0.97);
  EXPECT_LE(sumExact / sumNone, 1.0 + 1e-6);
}

TEST_F(VplPassesGpu, IntegratingSphereTailGivesEveryBounce) {
  // Every bounce in an integrating sphere keeps ρ of the flux, so the tail is exact: 2 or 3 bounces with
  // vpl_sample.tail give the infinite-bounce irradiance ρE/(1 − ρ); a ratio clamped to 0.25 gives bounce 2 × 4/3.
  const Scene scene = loadSceneFile(shippedScene("integrating_sphere.json"));
  const double rho = 0.5, radius = 1.0;
  const double e = spotTotalPower(scene.lights[0]).x / (4.0 * kPi * radius * radius);
  const glm::ivec2 size(32, 32);
  struct Case {
    int bounces;
    double maxRatio, expected;
  };
  for (const Case& k : {Case{2, 0.95, rho * e / (1.0 - rho)}, Case{3, 0.95, rho * e / (1.0 - rho)},
                        Case{2, 0.25, rho * e * (1.0 + rho / 0.75)}}) {
    Renderer renderer(scene, makeSettings(scene, size, {"vpl_sample.count=2048", "vpl_gather.bound=inf",
                                                        "vpl_gather.visibility=none", "vpl_sample.tail=on",
                                                        "vpl_sample.tail_max_ratio=" + std::to_string(k.maxRatio),
                                                        "vpl_sample.bounces=" + std::to_string(k.bounces)}));
    const LayeredImage img = renderLayers(renderer, scene.camera, {"indirect", "albedo"});
    double sum = 0.0;
    for (size_t i = 0; i < layer(img, "indirect").data.size(); i += 4) {
      const double albedo = layer(img, "albedo").data[i];
      ASSERT_GT(albedo, 0.0);
      sum += layer(img, "indirect").data[i] * kPi / albedo;
    }
    const double mean = sum / double(size.x * size.y);
    std::printf("integrating sphere, %d bounces + tail (r ≤ %.2f): mean E %.5f, analytic %.5f (ratio %.4f)\n",
                k.bounces, k.maxRatio, mean, k.expected, mean / k.expected);
    EXPECT_NEAR(mean / k.expected, 1.0, 0.01) << k.bounces << " bounces, r ≤ " << k.maxRatio;
  }
}

TEST_F(VplPassesGpu, ExactVisibilityDoesNotShadowTheSphere) {
  // A concave, curved receiver lit by VPLs on the same surface: the hardest case for shadow-map bias.
  const Scene scene = loadSceneFile(shippedScene("integrating_sphere.json"));
  auto sum = [&](const std::string& visibility) {
    Renderer renderer(scene, makeSettings(scene, {32, 32}, {"vpl_sample.count=128", "vpl_gather.bound=inf",
                                                            "vpl_gather.visibility=" + visibility}));
    const LayeredImage img = renderLayers(renderer, scene.camera, {"indirect"});
    double s = 0.0;
    for (size_t i = 0; i < layer(img, "indirect").data.size(); i += 4) s += layer(img, "indirect").data[i];
    return s;
  };
  const double ratio = sum("exact") / sum("none");
  std::printf("integrating sphere: exact / no visibility = %.4f\n", ratio);
  EXPECT_GT(ratio, 0.99);
  EXPECT_LE(ratio, 1.0 + 1e-6);
}

class BounceVisibility : public VplPassesGpu, public ::testing::WithParamInterface<const char*> {};

TEST_P(BounceVisibility, BounceVplsLieOnTheSceneAndCarryTheReflectedFlux) {
  const Scene scene = loadSceneFile(shippedScene("integrating_sphere.json"));
  const int count = 700;
  Renderer renderer(scene, makeSettings(scene, {32, 32}, {"vpl_sample.count=" + std::to_string(count),
                                                          "vpl_sample.bounces=3", "vpl_gather.visibility=none",
                                                          std::string("vpl_sample.bounce_visibility=") + GetParam()}));
  renderer.render(scene.camera, 0, 0.0);
  const std::vector<int> counts = manylight::vplCountsPerBounce(count, 3);
  const std::vector<gpu::VplGpu> vpls = readVpls(renderer, count);
  std::vector<double> flux(4, 0.0);
  int outward = 0;
  for (int i = 0; i < count; ++i) {
    const gpu::VplGpu& v = vpls[size_t(i)];
    const int expectedBounce = i < counts[0] ? 1 : i < counts[0] + counts[1] ? 2 : 3;
    ASSERT_EQ(int(v.positionBounce.w), expectedBounce) << "VPL " << i;
    EXPECT_NEAR(glm::length(glm::vec3(v.positionBounce)), 1.0, 0.01) << "on the sphere";
    outward += glm::dot(glm::vec3(v.normal), glm::vec3(v.positionBounce)) >= -0.99f;
    flux[size_t(expectedBounce)] += v.flux.x;
  }
  // Normals face inwards. A micro-rendered texel takes its cut node's mean normal, turned to face the source, and
  // its point on the node's shape: for a source a short chord away the two can disagree by the node's rounding
  // (measured: 2 of 700 VPLs, at bounce 3).
  EXPECT_LE(outward, std::string(GetParam()) == "micro" ? count / 200 : 0) << "VPLs whose normal does not face inwards";
  const double power = spotTotalPower(scene.lights[0]).x;
  for (int b = 1; b <= 3; ++b) {
    std::printf("bounce_visibility %s, bounce %d: %d VPLs carry %.5f W, ρ^%d Φ = %.5f W\n", GetParam(), b, counts[size_t(b - 1)], flux[size_t(b)], b,
                std::pow(0.5, b) * power);
    // Imperfect RSMs keep the points within 10 % of each texel's nearest depth: a curved surface loses a little.
    const double tolerance = std::string(GetParam()) == "ism" ? 0.02 : 0.01;
    EXPECT_NEAR(flux[size_t(b)] / (std::pow(0.5, b) * power), 1.0, tolerance) << "bounce " << b;
  }
}
INSTANTIATE_TEST_SUITE_P(ExactIsmAndMicro, BounceVisibility, ::testing::Values("exact", "ism", "micro"));

}  // namespace
}  // namespace ml::gputest
