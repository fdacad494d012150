// composite (combined = emission + direct + emitter_direct + indirect) and tonemap (GPU OpenColorIO shader vs the CPU processor) on a
// small scene with emissive surfaces and two spot lights.
#include <cstdio>

#include "GpuTestUtil.h"
#include "image/DisplayTransform.h"

namespace ml::gputest {
namespace {

class CompositePassGpu : public GpuTest {};
class TonemapPassGpu : public GpuTest {};

const glm::ivec2 kSize{61, 53};

TEST_F(CompositePassGpu, CombinedIsEmissionPlusDirectPlusIndirect) {
  const Scene scene = loadSceneFile(testScene("emissive_spot.json"));
  Renderer renderer(scene, makeSettings(scene, kSize, {"vpl_sample.count=64"}));
  const LayeredImage img =
      renderLayers(renderer, scene.camera, {"combined", "emission", "direct", "emitter_direct", "indirect", "albedo"});
  const ImageLayer& combined = layer(img, "combined");
  const ImageLayer& emission = layer(img, "emission");
  const ImageLayer& direct = layer(img, "direct");
  const ImageLayer& indirect = layer(img, "indirect");
  const ImageLayer& emitterDirect = layer(img, "emitter_direct");
  const ImageLayer& albedo = layer(img, "albedo");
  int emissive = 0, lit = 0, both = 0;
  double maxErr = 0.0;
  for (int y = 0; y < kSize.y; ++y) {
    for (int x = 0; x < kSize.x; ++x) {
      const glm::vec3 e = rgb(emission, x, y), d = rgb(direct, x, y), c = rgb(combined, x, y);
      const glm::vec3 ind = rgb(indirect, x, y), ed = rgb(emitterDirect, x, y);
      for (int k = 0; k < 3; ++k) {
        const float expected = e[k] + d[k] + ed[k] + ind[k];
        const double err = std::abs(double(c[k]) - expected);
        maxErr = std::max(maxErr, err);
        EXPECT_LE(err, 1e-6 * std::abs(expected) + 1e-9) << x << "," << y << " channel " << k;
      }
      EXPECT_EQ(combined.at(x, y, 3), albedo.at(x, y, 3)) << "combined alpha is the coverage";
      emissive += e.x > 0.0f;
      lit += d.x > 0.0f;
      both += e.x > 0.0f && d.x > 0.0f;
    }
  }
  EXPECT_GT(emissive, 100);
  EXPECT_GT(lit, 300);
  EXPECT_GT(both, 20) << "some pixels should be both emissive and lit";
  std::printf("[ measure  ] composite: max |combined - (emission + direct + emitter_direct + indirect)| = %.3g\n",
              maxErr);
}

TEST_F(TonemapPassGpu, DisplayMatchesCpuDisplayTransform) {
  const Scene scene = loadSceneFile(testScene("emissive_spot.json"));
  Renderer renderer(scene, makeSettings(scene, kSize));
  int worstOverall = 0;
  for (const std::string& view : DisplayTransform::views()) {
    const DisplayTransform cpu(view);
    for (float ev : {0.0f, 1.0f, -2.5f}) {
      Settings s = makeSettings(scene, kSize);
      s.set("tonemap.view", view);
      s.set("tonemap.exposure", ev);
      renderer.setSettings(s);
      const LayeredImage img = renderLayers(renderer, scene.camera, {"combined"});
      const DisplayImage gpu = renderer.readDisplay();
      const DisplayImage ref = cpu.apply(layer(img, "combined"), ev);
      ASSERT_EQ(gpu.rgba8.size(), ref.rgba8.size());
      int worst = 0, saturated = 0, mid = 0;
      for (size_t i = 0; i < gpu.rgba8.size(); ++i) {
        if (i % 4 == 3) continue;
        worst = std::max(worst, std::abs(int(gpu.rgba8[i]) - int(ref.rgba8[i])));
        saturated += ref.rgba8[i] == 255;
        mid += ref.rgba8[i] > 20 && ref.rgba8[i] < 235;
      }
      EXPECT_LE(worst, 1) << view << ", exposure " << ev;
      EXPECT_GT(mid, 500) << view << ", exposure " << ev << ": the comparison should cover mid tones";
      worstOverall = std::max(worstOverall, worst);
      std::printf("[ measure  ] tonemap \"%s\" at %+.1f EV: max code difference %d (%d saturated channels)\n",
                  view.c_str(), double(ev), worst, saturated);
    }
  }
  std::printf("[ measure  ] tonemap: max code difference over all views and exposures %d\n", worstOverall);
}

TEST_F(TonemapPassGpu, NormalSourceShowsHalfNormalPlusHalf) {
  const Scene scene = loadSceneFile(testScene("emissive_spot.json"));
  Renderer renderer(scene, makeSettings(scene, kSize, {"tonemap.source=normal"}));
  const LayeredImage img = renderLayers(renderer, scene.camera, {"normal"});
  const DisplayImage gpu = renderer.readDisplay();
  const ImageLayer& normal = layer(img, "normal");
  int worst = 0, covered = 0;
  for (int y = 0; y < kSize.y; ++y) {
    for (int x = 0; x < kSize.x; ++x) {
      const glm::vec3 n = rgb(normal, x, y);
      const bool any = n != glm::vec3(0.0f);
      covered += any;
      for (int c = 0; c < 3; ++c) {
        const float v = any ? n[c] * 0.5f + 0.5f : 0.0f;
        const int expected = int(std::lround(std::clamp(v, 0.0f, 1.0f) * 255.0f));
        const int got = gpu.rgba8[(size_t(y) * kSize.x + x) * 4 + size_t(c)];
        worst = std::max(worst, std::abs(got - expected));
      }
    }
  }
  EXPECT_GT(covered, kSize.x * kSize.y / 2);
  EXPECT_LE(worst, 1);
  std::printf("[ measure  ] tonemap.source=normal: max code difference %d\n", worst);
}

}  // namespace
}  // namespace ml::gputest
