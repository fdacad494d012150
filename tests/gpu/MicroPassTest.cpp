// micro vs CPU (engine/README.md, Tests): the raw atlas of the cut traversal against the CPU traversal of the same
// hierarchy (engine/passes/micro/MicroMath.h), VPL by VPL; the agreement with exact visibility is measured with the
// ISM's in IsmPassTest.cpp (one lookup code for both).
#include <cmath>
#include <map>

#include <glm/gtc/packing.hpp>

#include "GpuTestUtil.h"
#include "passes/common/ManyLightMath.h"
#include "passes/ism/IsmMath.h"
#include "passes/micro/MicroHierarchyGpu.h"
#include "passes/micro/MicroMath.h"
#include "passes/micro/PointHierarchy.h"
#include "passes/vpl_sample/VplSamplePass.h"
#include "shared/Ism.h"
#include "shared/Vpl.h"

namespace ml::gputest {
namespace {

class MicroPassGpu : public GpuTest {};

// The raw atlas of `count` VPLs with micro.traversal `traversal` (16×16 image, 32² tiles, 96 roots).
std::vector<float> rawAtlas(const Scene& scene, int count, const std::string& traversal, int roots = 96) {
  Renderer renderer(scene, makeSettings(scene, {16, 16},
                                        {"vpl_sample.count=" + std::to_string(count), "vpl_gather.visibility=micro",
                                         "micro.roots=" + std::to_string(roots), "micro.traversal=" + traversal}));
  renderer.render(scene.camera, 0, 0.0);
  return renderer.resources().get("micro.atlas_raw").readFloats();
}

TEST_F(MicroPassGpu, FragmentAndComputeTraversalsSplatTheSameAtlas) {
  // micro.traversal: fragments of a grid (each VPL a row of its roots, or several rows of 4096 when there are more;
  // at most 4096 rows a draw) or a compute dispatch run the same traversal; 4100 VPLs take two draws, 5000 roots two
  // rows a VPL.
  const Scene scene = loadSceneFile(shippedScene("cornell_spot.json"));
  for (const auto& [count, roots] : {std::pair{40, 96}, std::pair{4100, 96}, std::pair{40, 5000}}) {
    const std::vector<float> fragment = rawAtlas(scene, count, "fragment", roots),
                             compute = rawAtlas(scene, count, "compute", roots);
    ASSERT_EQ(fragment.size(), compute.size());
    long differ = 0, covered = 0;
    for (size_t i = 0; i < fragment.size(); ++i) {
      differ += fragment[i] != compute[i];
      covered += compute[i] < float(ML_ISM_EMPTY_DEPTH);
    }
    std::printf("%d VPLs, %d roots: %ld of %zu texels covered, %ld differ\n", count, roots, covered, compute.size(),
                differ);
    EXPECT_GT(covered, long(count) * 32 * 32 / 4);
    EXPECT_EQ(differ, 0) << count << " VPLs, " << roots << " roots";
  }
}

TEST_F(MicroPassGpu, RawAtlasMatchesTheCpuTraversal) {
  for (const std::string name : {"cornell_spot.json", "integrating_sphere.json"}) {
    const Scene scene = loadSceneFile(shippedScene(name));
    const int count = 40, tile = 32;
    Renderer renderer(scene, makeSettings(scene, {16, 16},
                                          {"vpl_sample.count=" + std::to_string(count), "vpl_gather.visibility=micro",
                                           "micro.tile_size=" + std::to_string(tile), "micro.roots=96"}));
    renderer.render(scene.camera, 0, 0.0);
    const Settings& s = renderer.settings();
    const gl::Texture& raw = renderer.resources().get("micro.atlas_raw");
    const int slots = raw.width() / tile * (raw.height() / tile);
    ASSERT_GE(slots, count);
    const auto layout = ism::atlasLayout(slots, tile, 1 << 14);
    const std::vector<float> gpu = raw.readFloats();
    std::vector<gpu::VplGpu> vpls(static_cast<size_t>(count));
    renderer.resources().getBuffer("vpl_sample.vpls").read(0, vpls.size() * sizeof(gpu::VplGpu), vpls.data());

    const float diameter = 2.0f * scene.bounds().radius();
    const PointHierarchy h = PointHierarchy::build(TriangleSoup::fromScene(scene),
                                                   float(s.getFloat("micro.leaf_size")) * diameter, 96);
    long same = 0, total = 0, covered = 0, used = 0;
    micro::TraversalStats stats;
    for (int v = 0; v < count; ++v) {
      if (vpls[size_t(v)].positionBounce.w == 0.0f) continue;
      ++used;
      std::vector<float> cpu(size_t(tile) * tile, float(ML_ISM_EMPTY_DEPTH));
      micro::splatVpl(h, glm::vec3(vpls[size_t(v)].positionBounce), glm::vec3(vpls[size_t(v)].normal), tile, diameter,
                      float(s.getFloat("micro.cut")), cpu, &stats);
      const glm::ivec2 o = layout->origin(v);
      for (int y = 0; y < tile; ++y)
        for (int x = 0; x < tile; ++x) {
          const float g = gpu[size_t(o.y + y) * raw.width() + size_t(o.x + x)], c = cpu[size_t(y) * tile + x];
          ++total;
          covered += c < float(ML_ISM_EMPTY_DEPTH);
          same += std::abs(g - c) <= 1e-5f;
        }
    }
    std::printf("%s: micro raw atlas, %ld of %ld texels as on the CPU (%ld covered, %ld VPLs; per VPL %ld nodes of %zu "
                "visited, %ld cut nodes and %ld leaves splatted, %ld texels written)\n",
                name.c_str(), same, total, covered, used, stats.visited / used, h.nodes().size(),
                stats.innerSplats / used, stats.leafSplats / used, stats.texelsWritten / used);
    EXPECT_GT(used, count / 2);
    EXPECT_GT(covered, total / 3);
    // A cut decision on a float border may go either way and change a texel or two.
    EXPECT_GE(double(same) / double(total), 0.998) << name;
  }
}

TEST_F(MicroPassGpu, BounceRsmMatchesTheCpuTraversal) {
  // vpl_sample.bounce_visibility = micro: each texel of a further-bounce RSM sees the node the CPU traversal finds
  // nearest (ties: the smallest index) and carries ρ Φ_j cos θ / π ω_p, ρ the node's mean albedo.
  const Scene scene = loadSceneFile(shippedScene("cornell_spot.json"));
  const int count = 64, sources = 8, res = 32, roots = 96;
  Renderer renderer(scene, makeSettings(scene, {16, 16},
                                        {"vpl_sample.count=" + std::to_string(count), "vpl_sample.bounces=2",
                                         "vpl_sample.bounce_visibility=micro", "vpl_gather.visibility=none",
                                         "vpl_sample.bounce_sources=" + std::to_string(sources),
                                         "vpl_sample.bounce_resolution=" + std::to_string(res),
                                         "micro.roots=" + std::to_string(roots)}));
  renderer.render(scene.camera, 0, 0.0);
  const Settings& s = renderer.settings();
  const auto* pass = dynamic_cast<const VplSamplePass*>(renderer.findPass("vpl_sample"));
  ASSERT_NE(pass, nullptr);
  const std::vector<int> counts = manylight::vplCountsPerBounce(count, 2);
  std::vector<gpu::VplGpu> vpls(static_cast<size_t>(count));
  renderer.resources().getBuffer("vpl_sample.vpls").read(0, vpls.size() * sizeof(gpu::VplGpu), vpls.data());
  const float diameter = 2.0f * scene.bounds().radius();
  const PointHierarchy h = PointHierarchy::build(TriangleSoup::fromScene(scene),
                                                 float(s.getFloat("micro.leaf_size")) * diameter, roots);
  const std::vector<glm::uvec4> bounceNodes = packBounceNodes(h, sceneTriangleAlbedo(scene));
  const float offset = manylight::bounceRandom(uint32_t(s.getInt("vpl_sample.seed")), 2).sourceOffset;
  long same = 0, covered = 0, total = 0;
  double gpuFlux = 0.0, cpuFlux = 0.0;
  for (int layer = 0; layer < sources; ++layer) {
    const int source = manylight::bounceSourceIndex(layer, sources, counts[0], offset);
    const gpu::VplGpu& vpl = vpls[size_t(source)];
    ASSERT_EQ(int(vpl.positionBounce.w), 1);
    std::vector<float> depth(size_t(res) * res, float(ML_ISM_EMPTY_DEPTH));
    std::vector<uint32_t> node(size_t(res) * res, ML_MICRO_INNER);
    micro::TraversalStats stats;
    stats.onWrite = [&](glm::ivec2 q, float d, uint32_t n) {
      const size_t i = size_t(q.y) * size_t(res) + size_t(q.x);
      if (d < depth[i] || (d == depth[i] && n < node[i])) {
        depth[i] = d;
        node[i] = n;
      }
    };
    std::vector<float> unused(size_t(res) * res, float(ML_ISM_EMPTY_DEPTH));
    micro::splatVpl(h, glm::vec3(vpl.positionBounce), glm::vec3(vpl.normal), res, diameter,
                    float(s.getFloat("vpl_sample.bounce_cut")), unused, &stats, bounceNodes.data(), uint32_t(source));
    const std::vector<float> gpu = pass->bounceFlux().readFloats(layer);
    const float scale = float(counts[0]) / float(sources);
    for (int y = 0; y < res; ++y)
      for (int x = 0; x < res; ++x) {
        const size_t i = size_t(y) * size_t(res) + size_t(x);
        glm::vec3 expected(0.0f);
        if (node[i] != ML_MICRO_INNER) {
          const glm::vec2 uv = (glm::vec2(x, y) + 0.5f) / float(res) * 2.0f - 1.0f;
          const float q = 1.0f + glm::dot(uv, uv);
          const float omega = 4.0f / (q * q) * 4.0f / float(res * res);
          expected = glm::vec3(glm::unpackUnorm4x8(bounceNodes[node[i]].x)) * glm::vec3(vpl.flux) *
                     (scale * micro::fromParaboloid(uv).z / 3.14159265f * omega);
          ++covered;
        }
        const glm::vec3 g(gpu[4 * i], gpu[4 * i + 1], gpu[4 * i + 2]);
        ++total;
        gpuFlux += double(g.x + g.y + g.z);
        cpuFlux += double(expected.x + expected.y + expected.z);
        const float err = glm::length(g - expected), mag = glm::length(expected);
        same += err <= 1e-4f * mag + 1e-12f;
      }
  }
  std::printf("micro bounce RSMs: %ld of %ld texels as on the CPU (%ld covered); flux GPU / CPU = %.6f\n", same, total,
              covered, gpuFlux / cpuFlux);
  EXPECT_GT(covered, total / 3);
  EXPECT_GE(double(same) / double(total), 0.998);
  EXPECT_NEAR(gpuFlux / cpuFlux, 1.0, 1e-3);
}

TEST_F(MicroPassGpu, BounceRsmFluxAgainstARayCast) {
  // Each further-bounce RSM's flux against one from a ray cast through every texel centre (the point-sampled truth
  // both kinds of map estimate): the triangle maps and the micro-rendered ones, source by source.
  const char* env = std::getenv("ML_MICRO_SCENE");
  const std::string name = env ? env : "cornell_spot.json";
  const Scene scene = loadSceneFile(shippedScene(name));
  // ML_MICRO_BOUNCES=3: the maps of bounce 3, whose sources are micro-placed bounce-2 VPLs (vpl_sample.temporal
  // stable, so they are spread evenly as bounce 2's are).
  const char* bouncesEnv = std::getenv("ML_MICRO_BOUNCES");
  const int bounces = bouncesEnv ? std::clamp(std::atoi(bouncesEnv), 2, 4) : 2;
  const int count = 64 * (bounces - 1), sources = 8, res = 64;
  const float diameter = 2.0f * scene.bounds().radius();
  const std::vector<glm::vec3> triangleAlbedo = sceneTriangleAlbedo(scene);
  std::map<std::string, std::vector<double>> flux;
  std::vector<double> truth(size_t(sources), 0.0);
  std::vector<double> voidFlux(size_t(sources), 0.0);
  for (const std::string visibility : {"exact", "micro"}) {
    Renderer renderer(scene, makeSettings(scene, {16, 16},
                                          {"vpl_sample.count=" + std::to_string(count),
                                           "vpl_sample.bounces=" + std::to_string(bounces), "vpl_sample.temporal=stable",
                                           "vpl_sample.bounce_visibility=" + visibility, "vpl_gather.visibility=none",
                                           "vpl_sample.bounce_sources=" + std::to_string(sources),
                                           "vpl_sample.bounce_resolution=" + std::to_string(res)}));
    renderer.render(scene.camera, 0, 0.0);
    const auto* pass = dynamic_cast<const VplSamplePass*>(renderer.findPass("vpl_sample"));
    ASSERT_NE(pass, nullptr);
    for (int layer = 0; layer < sources; ++layer) {
      const std::vector<float> gpu = pass->bounceFlux().readFloats(layer);
      double sum = 0.0;
      for (size_t i = 0; i < gpu.size(); i += 4) sum += double(gpu[i] + gpu[i + 1] + gpu[i + 2]);
      flux[visibility].push_back(sum);
    }
    if (visibility != "micro") continue;
    const Settings& s = renderer.settings();
    const std::vector<int> counts = manylight::vplCountsPerBounce(count, bounces);
    std::vector<gpu::VplGpu> vpls(static_cast<size_t>(count));
    renderer.resources().getBuffer("vpl_sample.vpls").read(0, vpls.size() * sizeof(gpu::VplGpu), vpls.data());
    const PointHierarchy h = PointHierarchy::build(TriangleSoup::fromScene(scene),
                                                   float(s.getFloat("micro.leaf_size")) * diameter, 64);
    // The last bounce's maps: sources among the VPLs of bounce `bounces` − 1.
    int previousFirst = 0;
    for (int b = 0; b + 2 < bounces; ++b) previousFirst += counts[size_t(b)];
    const int previousCount = counts[size_t(bounces - 2)];
    const float offset = manylight::bounceRandom(uint32_t(s.getInt("vpl_sample.seed")), bounces).sourceOffset;
    for (int layer = 0; layer < sources; ++layer) {
      const gpu::VplGpu& vpl =
          vpls[size_t(previousFirst + manylight::bounceSourceIndex(layer, sources, previousCount, offset))];
      const micro::Frame f = micro::frameOf(glm::vec3(vpl.normal));
      const float scale = float(previousCount) / float(sources);
      for (int y = 0; y < res; ++y)
        for (int x = 0; x < res; ++x) {
          const glm::vec2 uv = (glm::vec2(x, y) + 0.5f) / float(res) * 2.0f - 1.0f;
          if (glm::dot(uv, uv) >= 1.0f) continue;
          const glm::vec3 local = micro::fromParaboloid(uv);
          const glm::vec3 dir = glm::normalize(f.t * local.x + f.b * local.y + f.n * local.z);
          const float q = 1.0f + glm::dot(uv, uv);
          const double omega = 4.0 / (q * q) * 4.0 / double(res * res);
          const glm::vec3 phi = glm::vec3(vpl.flux) * float(scale * local.z / 3.14159265 * omega);
          // The hierarchy as a BVH: its leaves tile every triangle exactly.
          const auto [d, leaf] = h.rayCast(glm::vec3(vpl.positionBounce), dir, 0, 1e-4f);
          if (d < 0.0f) {
            voidFlux[size_t(layer)] += double(phi.x + phi.y + phi.z);
            continue;
          }
          const glm::vec3 a = triangleAlbedo[h.sources()[h.nodes()[leaf].leafIndex].triangle];
          truth[size_t(layer)] += double(glm::dot(a, phi));
        }
    }
  }
  double te = 0.0, tm = 0.0, tt = 0.0;
  for (int layer = 0; layer < sources; ++layer) {
    std::printf("%s source %d: triangle maps %.5f, micro %.5f, ray cast %.5f W (%.5f W through to nothing)\n",
                name.c_str(), layer, flux["exact"][size_t(layer)], flux["micro"][size_t(layer)], truth[size_t(layer)],
                voidFlux[size_t(layer)]);
    te += flux["exact"][size_t(layer)];
    tm += flux["micro"][size_t(layer)];
    tt += truth[size_t(layer)];
  }
  std::printf("%s: over the ray cast, triangle maps %.4f, micro-rendered %.4f\n", name.c_str(), te / tt, tm / tt);
  // Measured (cornell_spot, bounce 2): triangle maps 0.9990, micro-rendered 0.9993 (1.0122 with discs and spheres
  // for cut nodes, 1.0026 with rectangles and boxes, before the coverage test); ML_MICRO_SCENE=cornell_dense.json:
  // 0.9941, and its bounce-3 maps (ML_MICRO_BOUNCES=3) 0.9948 (1.0549 with rectangles alone).
  EXPECT_NEAR(te / tt, 1.0, 0.01);
  EXPECT_NEAR(tm / tt, 1.0, 0.01);
}

}  // namespace
}  // namespace ml::gputest

namespace ml::gputest {
namespace {
// Tuning aid (not run by ctest): which nodes write the texel toward ML_MICRO_X seen from the VPL at ML_MICRO_Y
// (normal ML_MICRO_N), each "x y z", on ML_MICRO_SCENE (cornell_spot.json), tile ML_MICRO_TILE (32).
TEST(MicroDebug, DISABLED_WritersOfATexel) {
  auto vec = [](const char* name, glm::vec3 def) {
    const char* e = std::getenv(name);
    glm::vec3 v = def;
    if (e) std::sscanf(e, "%f %f %f", &v.x, &v.y, &v.z);
    return v;
  };
  const char* sceneName = std::getenv("ML_MICRO_SCENE");
  const Scene scene = loadSceneFile(shippedScene(sceneName ? sceneName : "cornell_spot.json"));
  const glm::vec3 y = vec("ML_MICRO_Y", {0, 0, 0}), n = glm::normalize(vec("ML_MICRO_N", {0, 1, 0})),
                  x = vec("ML_MICRO_X", {0, 2, 0});
  const int tile = std::getenv("ML_MICRO_TILE") ? std::atoi(std::getenv("ML_MICRO_TILE")) : 32;
  const float diameter = 2.0f * scene.bounds().radius();
  const PointHierarchy h = PointHierarchy::build(TriangleSoup::fromScene(scene), diameter / 128.0f, 512);
  const micro::Frame f = micro::frameOf(n);
  const glm::ivec2 target = micro::texelOf(f.local(x - y), tile);
  std::printf("texel (%d %d), receiver at %.4f\n", target.x, target.y, glm::length(x - y));
  std::vector<float> depth(size_t(tile) * tile, 1.0f);
  micro::TraversalStats stats;
  stats.onWrite = [&](glm::ivec2 q, float d, uint32_t node) {
    if (q != target) return;
    const MicroNode& m = h.nodes()[node];
    std::printf("  node %u %s centre (%.4f %.4f %.4f) r %.4f depth %.4f m\n", node, m.leaf(node) ? "leaf" : "inner",
                m.center.x, m.center.y, m.center.z, m.radius, d * diameter);
  };
  micro::splatVpl(h, y, n, tile, diameter, 1.0f, depth, &stats);
}
}  // namespace
}  // namespace ml::gputest
