// The gather's speed-ups (engine/README.md, vpl_gather): exact per-tile culling changes no pixel, on surface VPLs,
// emitter VPLs, media VPLs and with interleaving; hierarchical shading stays within a small error of the
// full-resolution gather, shades at full resolution along edges, and writes no NaN.
#include <cmath>
#include <cstdio>

#include "GpuTestUtil.h"
#include "image/Metrics.h"

namespace ml::gputest {
namespace {

class GatherScalingGpu : public GpuTest {};

LayeredImage renderWith(const Scene& scene, glm::ivec2 size, std::vector<std::string> settings,
                        const std::vector<std::string>& layers) {
  Renderer renderer(scene, makeSettings(scene, size, settings));
  return renderLayers(renderer, scene.camera, layers);
}

// 1 where the depth layer sees a surface: the mask of image/Metrics.h's relMse.
ImageLayer coverage(const ImageLayer& depth) {
  ImageLayer mask = depth;
  for (float& v : mask.data) v = v > 0.0f ? 1.0f : 0.0f;
  return mask;
}

void expectFinite(const ImageLayer& l, const std::string& what) {
  for (float v : l.data) ASSERT_TRUE(std::isfinite(v)) << what << ": a non-finite value";
}

// Culling on and off, everything else equal: the same image (float rounding aside; none seen on llvmpipe).
void expectCullingChangesNothing(const Scene& scene, glm::ivec2 size, const std::vector<std::string>& settings,
                                 const std::vector<std::string>& layers, const std::string& what,
                                 double minCulled) {
  std::vector<std::string> on = settings, off = settings;
  on.push_back("vpl_gather.cull=true");
  off.push_back("vpl_gather.cull=false");
  std::vector<std::string> withLevel = layers;
  withLevel.push_back("gather_level");
  const LayeredImage a = renderWith(scene, size, on, withLevel);
  const LayeredImage b = renderWith(scene, size, off, layers);
  for (const std::string& name : layers) {
    const ImageLayer &la = layer(a, name), &lb = layer(b, name);
    expectFinite(la, what + " " + name);
    double worst = 0.0, peak = 0.0;
    for (size_t i = 0; i < la.data.size(); ++i) {
      worst = std::max(worst, std::abs(double(la.data[i]) - lb.data[i]));
      peak = std::max(peak, std::abs(double(lb.data[i])));
    }
    EXPECT_LE(worst, 1e-6 * peak) << what << ": culling changed layer " << name;
  }
  // Culling must actually skip something (a test that passes with culling doing nothing proves little).
  const ImageLayer& level = layer(a, "gather_level");
  double culled = 0.0;
  int n = 0;
  for (int y = 0; y < level.height; ++y)
    for (int x = 0; x < level.width; ++x)
      if (level.at(x, y, 0) >= 0.0f) {
        culled += level.at(x, y, 1);
        ++n;
      }
  std::printf("%s: %.3f of the VPL-pixel pairs culled\n", what.c_str(), n ? culled / n : 0.0);
  EXPECT_GT(n ? culled / n : 0.0, minCulled) << what;
}

TEST_F(GatherScalingGpu, CullingChangesNoPixel) {
  const Scene spot = loadSceneFile(shippedScene("cornell_spot.json"));
  for (const std::string visibility : {"exact", "ism"})
    for (int k : {1, 2})
      expectCullingChangesNothing(spot, {64, 64},
                                  {"vpl_sample.count=256", "vpl_gather.visibility=" + visibility,
                                   "vpl_gather.interleave=" + std::to_string(k), "shadow_exact.resolution=64"},
                                  {"indirect", "residual"},
                                  "cornell_spot, " + visibility + ", k = " + std::to_string(k), 0.05);
  // With hierarchical shading (the program's default) the blocks' mean positions and normals are culled by the
  // same tile bounds: still the same image.
  for (int k : {1, 2})
    expectCullingChangesNothing(spot, {64, 64},
                                {"vpl_sample.count=256", "vpl_gather.hierarchical=true",
                                 "vpl_gather.interleave=" + std::to_string(k), "shadow_exact.resolution=64"},
                                {"indirect", "residual"}, "cornell_spot, hierarchical, k = " + std::to_string(k), 0.05);
  const Scene emitters = loadSceneFile(testScene("emissive_spot.json"));
  expectCullingChangesNothing(emitters, {48, 48}, {"vpl_sample.count=128", "emitters.count=64"},
                              {"indirect", "residual", "emitter_direct"}, "emissive_spot, emitters", 0.02);
}

TEST_F(GatherScalingGpu, CullingChangesNoPixelWithMediaVpls) {
  const std::filesystem::path smokeVdb = std::filesystem::path(ML_ASSETS_DIR) / "vdb_smoke" / "smoke.vdb";
  if (!std::filesystem::is_regular_file(smokeVdb))
    GTEST_SKIP() << "no " << smokeVdb.string() << ": cornell_smoke needs ../shared/assets (the OpenVDB smoke plume)";
  const Scene smoke = loadSceneFile(shippedScene("cornell_smoke.json"));
  expectCullingChangesNothing(smoke, {48, 48}, {"vpl_sample.count=128", "vpl_sample.media_count=64"},
                              {"indirect", "residual"}, "cornell_smoke", 0.01);
}

TEST_F(GatherScalingGpu, HierarchicalShadingStaysCloseToTheFullResolutionGather) {
  const Scene scene = loadSceneFile(shippedScene("cornell_spot.json"));
  const glm::ivec2 size(128, 128);
  // The reference: every VPL at every pixel. With interleaving, hierarchical shading must add at most 2e-4 to the
  // error the full-resolution interleaved gather already has against it.
  const std::vector<std::string> common = {"vpl_sample.count=256", "vpl_gather.visibility=exact",
                                           "shadow_exact.resolution=64", "vpl_gather.hierarchical=false"};
  const LayeredImage reference = renderWith(scene, size, common, {"indirect", "depth"});
  for (int k : {1, 2, 3}) {
    std::vector<std::string> base = common;
    base.push_back("vpl_gather.interleave=" + std::to_string(k));
    std::vector<std::string> hier = base;
    hier.push_back("vpl_gather.hierarchical=true");
    const LayeredImage full = k == 1 ? reference : renderWith(scene, size, base, {"indirect", "depth"});
    const LayeredImage h = renderWith(scene, size, hier, {"indirect", "residual", "gather_level", "depth"});
    for (const std::string name : {"indirect", "residual", "gather_level"}) expectFinite(layer(h, name), name);
    const ImageLayer &depth = layer(full, "depth"), &level = layer(h, "gather_level");
    const ImageLayer mask = coverage(depth);
    const double err = relMse(layer(h, "indirect"), layer(reference, "indirect"), {&mask});
    const double errFull = relMse(layer(full, "indirect"), layer(reference, "indirect"), {&mask});
    double sumH = 0.0, sumF = 0.0;
    int coarse = 0, covered = 0, background = 0;
    for (int y = 0; y < size.y; ++y)
      for (int x = 0; x < size.x; ++x) {
        const bool seen = depth.at(x, y, 0) > 0.0f;
        if (!seen) {
          background += level.at(x, y, 0) < 0.0f;
          continue;
        }
        ++covered;
        coarse += level.at(x, y, 0) >= 1.0f;
        sumH += layer(h, "indirect").at(x, y, 0);
        sumF += layer(reference, "indirect").at(x, y, 0);
      }
    std::printf("hierarchical, k = %d: relMSE %.3g (full resolution: %.3g) vs every VPL at every pixel, energy %.5f, "
                "%.3f of pixels coarse\n", k, err, errFull, sumH / sumF, double(coarse) / covered);
    EXPECT_LT(err, errFull + 2e-4) << "k = " << k;
    EXPECT_NEAR(sumH / sumF, 1.0, 0.01) << "k = " << k;
    EXPECT_GT(double(coarse) / covered, 0.35) << "much of the box is shaded coarse";
    EXPECT_EQ(background, size.x * size.y - covered) << "background pixels are level -1";
    // The box's back corners are creases: pixels on both sides of a crease are shaded at full resolution. Find
    // a crease as a jump of the normal between horizontal neighbours and check that both sides are level 0.
    Renderer probe(scene, makeSettings(scene, size, base));
    const LayeredImage normals = renderLayers(probe, scene.camera, {"normal"});
    const ImageLayer& n = layer(normals, "normal");
    int creases = 0, fine = 0;
    for (int y = 0; y < size.y; ++y)
      for (int x = 0; x + 1 < size.x; ++x) {
        if (depth.at(x, y, 0) <= 0.0f || depth.at(x + 1, y, 0) <= 0.0f) continue;
        const glm::vec3 a = rgb(n, x, y), b = rgb(n, x + 1, y);
        if (glm::dot(a, b) > 0.5f) continue;
        ++creases;
        fine += level.at(x, y, 0) == 0.0f && level.at(x + 1, y, 0) == 0.0f;
      }
    EXPECT_GT(creases, 50);
    EXPECT_EQ(fine, creases) << "pixels next to a crease are shaded at full resolution";
  }
}

TEST_F(GatherScalingGpu, HierarchicalOffIsLevelZeroEverywhere) {
  const Scene scene = loadSceneFile(shippedScene("cornell_spot.json"));
  const LayeredImage img = renderWith(scene, {32, 32}, {"vpl_sample.count=64", "vpl_gather.cull=false",
                                                            "vpl_gather.hierarchical=false"},
                                      {"gather_level", "depth"});
  const ImageLayer &level = layer(img, "gather_level"), &depth = layer(img, "depth");
  for (int y = 0; y < 32; ++y)
    for (int x = 0; x < 32; ++x) {
      EXPECT_EQ(level.at(x, y, 0), depth.at(x, y, 0) > 0.0f ? 0.0f : -1.0f);
      EXPECT_EQ(level.at(x, y, 1), 0.0f) << "nothing culled with vpl_gather.cull false";
    }
}

}  // namespace
}  // namespace ml::gputest
