// ism vs CPU evaluations (engine/README.md, Tests): the raw atlas against a CPU splat of the same points (both splat
// methods), the GPU pull-push against the CPU pull-push of the same raw atlas, and the agreement of ISM
// visibility with exact (hemicube) visibility over every lookup the gather makes, with the indirect images.
#include "GpuTestUtil.h"
#include "passes/common/ManyLightMath.h"
#include "passes/ism/IsmMath.h"
#include "passes/ism/IsmPointSet.h"
#include "passes/micro/PointHierarchy.h"
#include "shared/Ism.h"
#include "shared/Vpl.h"

namespace ml::gputest {
namespace {

class IsmPassGpu : public GpuTest {};

std::vector<gpu::VplGpu> readVplList(const Renderer& renderer, int count) {
  std::vector<gpu::VplGpu> v(static_cast<size_t>(count));
  renderer.resources().getBuffer("vpl_sample.vpls").read(0, v.size() * sizeof(gpu::VplGpu), v.data());
  return v;
}

// The raw atlas a CPU splat of the same point set gives (GL texel order, row 0 at the bottom).
std::vector<float> cpuSplat(const Scene& scene, const std::vector<gpu::VplGpu>& vpls, const ism::AtlasLayout& layout,
                            int pointsPerMap, uint32_t seed) {
  const TriangleSoup soup = TriangleSoup::fromScene(scene);
  const int vplCount = int(vpls.size());
  const int slices = std::max(1, std::min(vplCount, kMaxIsmPoints / pointsPerMap));
  const IsmPointSet set = IsmPointSet::build(soup, pointsPerMap, slices, seed);
  const std::vector<glm::vec4> points = set.worldPositions(soup);
  const double far = 2.0 * double(scene.bounds().radius());
  std::vector<float> atlas(size_t(layout.width()) * layout.height(), float(ML_ISM_EMPTY_DEPTH));
  for (int v = 0; v < vplCount; ++v) {
    if (vpls[size_t(v)].positionBounce.w == 0.0f) continue;
    const glm::dvec3 y(vpls[size_t(v)].positionBounce), n(vpls[size_t(v)].normal);
    const glm::ivec2 origin = layout.origin(v);
    for (int j = 0; j < pointsPerMap; ++j) {
      const auto s = ism::projectPoint(glm::dvec3(points[size_t((v % slices) * pointsPerMap + j)]), y, n, layout.tile, far);
      if (!s) continue;
      float& t = atlas[size_t(origin.y + s->texel.y) * layout.width() + origin.x + s->texel.x];
      t = std::min(t, float(s->depth));
    }
  }
  return atlas;
}

TEST_F(IsmPassGpu, RawAtlasMatchesACpuSplatOfTheSamePoints) {
  const Scene scene = loadSceneFile(shippedScene("cornell_spot.json"));
  const int count = 48, points = 2048, tile = 32;
  for (const std::string splat : {"raster", "compute"}) {
    Renderer renderer(scene, makeSettings(scene, {16, 16},
                                          {"vpl_sample.count=" + std::to_string(count), "vpl_gather.visibility=ism",
                                           "ism.points_per_map=" + std::to_string(points), "ism.splat=" + splat,
                                           "ism.tile_size=" + std::to_string(tile), "ism.seed=4"}));
    renderer.render(scene.camera, 0, 0.0);
    const gl::Texture& raw = renderer.resources().get("ism.atlas_raw");
    const auto layout = ism::atlasLayout(count, tile, 1 << 14);
    ASSERT_EQ(raw.width(), layout->width());
    ASSERT_EQ(raw.height(), layout->height());
    const std::vector<float> gpu = raw.readFloats();
    const std::vector<float> cpu = cpuSplat(scene, readVplList(renderer, count), *layout, points, 4);
    int same = 0, filled = 0;
    for (size_t i = 0; i < cpu.size(); ++i) {
      filled += cpu[i] < float(ML_ISM_EMPTY_DEPTH);
      same += std::abs(gpu[i] - cpu[i]) < 1e-5f;
    }
    std::printf("ism raw atlas (%s): %d of %zu texels as on the CPU (%d covered)\n", splat.c_str(), same, cpu.size(), filled);
    EXPECT_GT(filled, int(cpu.size()) / 10);
    // A point on a texel border may fall either way in float.
    EXPECT_GE(double(same) / double(cpu.size()), 0.999) << splat;
  }
}

TEST_F(IsmPassGpu, PullPushMatchesTheCpuPullPushOfTheRawAtlas) {
  const Scene scene = loadSceneFile(shippedScene("cornell_spot.json"));
  for (int tile : {16, 64}) {
    Renderer renderer(scene, makeSettings(scene, {16, 16},
                                          {"vpl_sample.count=37", "vpl_gather.visibility=ism", "ism.points_per_map=1024",
                                           "ism.tile_size=" + std::to_string(tile), "ism.splat=compute"}));
    renderer.render(scene.camera, 0, 0.0);
    const gl::Texture& raw = renderer.resources().get("ism.atlas_raw");
    const gl::Texture& filled = renderer.resources().get("ism.atlas");
    ASSERT_NE(&raw, &filled);
    const std::vector<float> rawTexels = raw.readFloats();
    ism::DepthImage in(raw.width(), raw.height());
    for (size_t i = 0; i < rawTexels.size(); ++i) {
      in.depth[i] = rawTexels[i];
      in.weight[i] = rawTexels[i] < float(ML_ISM_EMPTY_DEPTH) ? 1.0f : 0.0f;
    }
    const ism::DepthImage cpu = ism::pullPush(in, tile);
    const std::vector<float> gpu = filled.readFloats();  // RG: depth, weight
    double worst = 0.0;
    int holes = 0;
    for (size_t i = 0; i < cpu.depth.size(); ++i) {
      worst = std::max(worst, double(std::abs(gpu[2 * i] - cpu.depth[i])));
      holes += in.weight[i] == 0.0f;
    }
    std::printf("ism pull-push, tile %d: %d holes filled, worst |GPU − CPU| %.2e\n", tile, holes, worst);
    EXPECT_GT(holes, 0);
    EXPECT_LT(worst, 1e-5) << "tile " << tile;
    // 37 VPLs in a 7×6 atlas: the five unused tiles stay empty.
    const auto layout = ism::atlasLayout(37, tile, 1 << 14);
    for (int v = 37; v < layout->columns * layout->rows; ++v) {
      const glm::ivec2 o = layout->origin(v);
      EXPECT_EQ(gpu[2 * (size_t(o.y + tile / 2) * raw.width() + o.x + tile / 2)], float(ML_ISM_EMPTY_DEPTH));
    }
  }
}

// ---- ISM against exact visibility, lookup by lookup -------------------------------------------------------

// CPU twins of gather.frag's two lookups (exactVisibility, ismVisibility in glsl/common/ism.glsl).
struct Atlas {
  std::vector<float> texels;
  int width = 0, channels = 1;
  float at(int x, int y) const { return texels[(size_t(y) * width + x) * channels]; }
  // The ISM atlas's second channel: the footprint of a value pull-push filled (1 where splatted, or one channel).
  float footprint(int x, int y) const {
    return channels > 1 ? std::max(texels[(size_t(y) * width + x) * channels + 1], 1.0f) : 1.0f;
  }
};

glm::dvec3 toFrame(const glm::dvec3& v, const glm::dvec3& t, const glm::dvec3& b, const glm::dvec3& n) {
  return {glm::dot(v, t), glm::dot(v, b), glm::dot(v, n)};
}

int hemicubeFace(const glm::dvec3& d) {
  const glm::dvec3 a = glm::abs(d);
  if (d.z >= a.x && d.z >= a.y) return 0;
  if (a.x >= a.y) return d.x > 0.0 ? 1 : 2;
  return d.y > 0.0 ? 3 : 4;
}
glm::dvec3 hemicubeFaceCoordinates(int face, const glm::dvec3& d) {
  switch (face) {
    case 0: return d;
    case 1: return {d.y, d.z, d.x};
    case 2: return {d.y, d.z, -d.x};
    case 3: return {d.x, d.z, d.y};
    default: return {d.x, d.z, -d.y};
  }
}

double pcf(const Atlas& atlas, glm::ivec2 origin, int res, glm::dvec2 texel, double dq, double far) {
  const glm::dvec2 base = glm::floor(texel), w = texel - base;
  double lit = 0.0;
  for (int j = 0; j < 4; ++j) {
    const glm::ivec2 o(j & 1, j >> 1);
    const glm::ivec2 tc = glm::clamp(glm::ivec2(base) + o, glm::ivec2(0), glm::ivec2(res - 1));
    const double stored = double(atlas.at(origin.x + tc.x, origin.y + tc.y)) * far;
    const double weight = (o.x == 1 ? w.x : 1.0 - w.x) * (o.y == 1 ? w.y : 1.0 - w.y);
    lit += dq <= stored ? weight : 0.0;
  }
  return lit;
}

double exactLookup(const Atlas& atlas, int columns, int res, double far, double bias, double normalOffset, int index,
                   const glm::dvec3& y, const glm::dvec3& n, const glm::dvec3& x, const glm::dvec3& nx) {
  glm::dvec3 t, b;
  manylight::orthonormalFrame(n, t, b);
  const double dist = glm::length(x - y);
  const glm::dvec3 q = x + nx * (normalOffset * 2.0 * dist / res);
  glm::dvec3 local = toFrame(q - y, t, b, n);
  local.z = std::max(local.z, 0.0);
  const int face = hemicubeFace(local);
  const glm::dvec3 f = hemicubeFaceCoordinates(face, local);
  if (f.z <= 0.0) return 1.0;
  const int tile = index * ML_VPL_SHADOW_FACES + face;
  const glm::ivec2 origin(tile % columns * res, tile / columns * res);
  return pcf(atlas, origin, res, (glm::dvec2(f) / f.z * 0.5 + 0.5) * double(res) - 0.5, glm::length(q - y) - bias, far);
}

double ismLookup(const Atlas& atlas, const ism::AtlasLayout& layout, double far, double depthBias, double normalOffset,
                 int index, const glm::dvec3& y, const glm::dvec3& n, const glm::dvec3& x, const glm::dvec3& nx) {
  glm::dvec3 t, b;
  manylight::orthonormalFrame(n, t, b);
  const glm::dvec3 local0 = toFrame(x - y, t, b, n);
  const double dist0 = glm::length(local0);
  const glm::dvec2 uv0 = manylight::paraboloidFromDirection(local0 / std::max(dist0, 1e-20));
  const glm::dvec3 q = x + nx * (normalOffset * ism::texelFootprint(dist0, uv0, layout.tile));
  glm::dvec3 local = toFrame(q - y, t, b, n);
  local.z = std::max(local.z, 0.0);
  const double dist = glm::length(local);
  if (!(dist > 0.0)) return 1.0;
  const glm::dvec2 uv = manylight::paraboloidFromDirection(local / dist);
  const double cosX = glm::dot(nx, glm::normalize(y - x));
  const double slope = std::min(1.0 / std::max(cosX, 1e-6), ML_ISM_MAX_BIAS_SLOPE);
  const double footprint = depthBias * ism::texelFootprint(dist, uv, layout.tile);
  // glsl/common/ism.glsl: per tap, bias = depthBias · footprint · (1 + (slope − 1) g).
  const glm::dvec2 texel = (uv * 0.5 + 0.5) * double(layout.tile) - 0.5;
  const glm::dvec2 base = glm::floor(texel), w = texel - base;
  const glm::ivec2 origin = layout.origin(index);
  double lit = 0.0;
  for (int j = 0; j < 4; ++j) {
    const glm::ivec2 o(j & 1, j >> 1);
    const glm::ivec2 tc = glm::clamp(glm::ivec2(base) + o, glm::ivec2(0), glm::ivec2(layout.tile - 1));
    const double stored = double(atlas.at(origin.x + tc.x, origin.y + tc.y)) * far;
    const double g = atlas.footprint(origin.x + tc.x, origin.y + tc.y);
    const double weight = (o.x == 1 ? w.x : 1.0 - w.x) * (o.y == 1 ? w.y : 1.0 - w.y);
    lit += dist - footprint * (1.0 + (slope - 1.0) * g) <= stored ? weight : 0.0;
  }
  return lit;
}

struct Agreement {
  long lookups = 0, same = 0;
  long falseShadow = 0, leak = 0;  // ISM shadowed where exact is lit; ISM lit where exact is shadowed
  double energyRatio = 0.0;  // Σ indirect (ISM) / Σ indirect (exact)
  // ML_ISM_DIAGNOSE: disagreements by depth gap to the nearest tap (footprints: <2, <4, <8, <16, more), by the
  // receiver's cos toward the VPL (<0.25, <0.5, more), by distance (<0.1, <0.25, more × far), by rim (|uv|² > 0.8).
  long falseGap[5] = {}, leakGap[5] = {}, falseCos[3] = {}, leakCos[3] = {}, falseDist[3] = {}, leakDist[3] = {};
  long falseRim[2] = {}, leakRim[2] = {};
  long falseTruth[2] = {}, leakTruth[2] = {};  // ray cast from receiver to VPL: clear, blocked
  // With `truth` (ismAgreement): every lookup against a ray cast from the receiver to the VPL through the scene's
  // triangles (the visibility both kinds of map approximate): how often the exact maps and the maps under test
  // agree with it.
  long truthLookups = 0, exactTruth = 0, mapTruth = 0;
};

// Ray-cast visibility between receiver x and VPL y through every triangle of the scene (a PointHierarchy with one
// leaf per triangle as the BVH): 1 clear, 0 blocked. The ends are moved in by 1e-3 of the distance (the receiver
// and the VPL lie on surfaces).
struct RayCastVisibility {
  explicit RayCastVisibility(const Scene& scene)
      : bvh(PointHierarchy::build(TriangleSoup::fromScene(scene), 4.0f * scene.bounds().radius(), 1)) {}
  bool clear(const glm::dvec3& x, const glm::dvec3& y) const {
    const double len = glm::length(y - x);
    const glm::vec3 d(glm::normalize(y - x));
    const float hit = bvh.rayCast(glm::vec3(x), d, 0, float(1e-3 * len)).first;
    return !(hit > 0.0f && double(hit) < len * (1.0 - 1e-3));
  }
  PointHierarchy bvh;
};

Agreement ismAgreement(const Scene& scene, glm::ivec2 size, int count, const std::vector<std::string>& ismSettings,
                       bool truth = false) {
  std::vector<std::string> common = {"vpl_sample.count=" + std::to_string(count), "vpl_gather.bound=inf"};
  std::vector<std::string> exactSet = common, ismSet = common;
  exactSet.push_back("vpl_gather.visibility=exact");
  ismSet.push_back("vpl_gather.visibility=ism");
  // "exact:k=v" items set the exact maps (the reference), the rest the imperfect ones (and may switch to micro).
  for (const std::string& item : ismSettings)
    (item.rfind("exact:", 0) == 0 ? exactSet : ismSet).push_back(item.rfind("exact:", 0) == 0 ? item.substr(6) : item);
  const bool micro = std::find(ismSettings.begin(), ismSettings.end(), "vpl_gather.visibility=micro") != ismSettings.end();
  const std::string pass = micro ? "micro" : "ism";
  const bool diagnose = std::getenv("ML_ISM_DIAGNOSE") != nullptr;
  Renderer exact(scene, makeSettings(scene, size, exactSet));
  const LayeredImage exactImage = renderLayers(exact, scene.camera, {"indirect"});
  Renderer imperfect(scene, makeSettings(scene, size, ismSet));
  const LayeredImage ismImage = renderLayers(imperfect, scene.camera, {"indirect"});

  const Settings& es = exact.settings();
  const Settings& is = imperfect.settings();
  const gl::Texture& exactTex = exact.resources().get("shadow_exact.atlas");
  const gl::Texture& ismTex = imperfect.resources().get(pass + ".atlas");
  const Atlas exactAtlas{exactTex.readFloats(), exactTex.width(), 1};
  const Atlas ismAtlas{ismTex.readFloats(), ismTex.width(), gl::channelCount(ismTex.format())};
  const int res = es.getInt("shadow_exact.resolution");
  const auto layout = ism::atlasLayout(count, is.getInt(pass + ".tile_size"), 1 << 14);
  const double far = 2.0 * double(scene.bounds().radius());
  const std::vector<gpu::VplGpu> vpls = readVplList(exact, count), vplsIsm = readVplList(imperfect, count);
  int nc = 0;
  const std::vector<float> pos = readResourceTopDown(exact, "gbuffer.position", &nc);
  const std::vector<float> nrm = readResourceTopDown(exact, "gbuffer.normal", &nc);
  // Ray casts for `truth`, and for ML_ISM_DIAGNOSE's split of the disagreements with ML_ISM_RAYCAST.
  const bool castDisagreements = diagnose && std::getenv("ML_ISM_RAYCAST");
  const std::optional<RayCastVisibility> rays =
      truth || castDisagreements ? std::optional<RayCastVisibility>(scene) : std::nullopt;
  Agreement a;
  for (size_t i = 0; i < pos.size() / 4; ++i) {
    if (pos[i * 4 + 3] == 0.0f) continue;
    const glm::dvec3 x(pos[i * 4], pos[i * 4 + 1], pos[i * 4 + 2]), nx(nrm[i * 4], nrm[i * 4 + 1], nrm[i * 4 + 2]);
    for (int v = 0; v < count; ++v) {
      const gpu::VplGpu& vpl = vpls[size_t(v)];
      EXPECT_EQ(vpl.positionBounce, vplsIsm[size_t(v)].positionBounce) << "both frames draw the same VPLs";
      if (vpl.positionBounce.w == 0.0f) continue;
      const glm::dvec3 y(vpl.positionBounce), n(vpl.normal);
      if (manylight::geometryTerm(x, nx, y, n) <= 0.0) continue;  // the gather makes no lookup
      const double ve = exactLookup(exactAtlas, exactTex.width() / res, res, far, es.getFloat("shadow_exact.bias"),
                                    es.getFloat("shadow_exact.normal_offset"), v, y, n, x, nx);
      const double vi = ismLookup(ismAtlas, *layout, far, is.getFloat(pass + ".depth_bias"),
                                  is.getFloat(pass + ".normal_offset"), v, y, n, x, nx);
      ++a.lookups;
      if (truth) {
        const bool clear = rays->clear(x, y);
        ++a.truthLookups;
        a.exactTruth += (ve >= 0.5) == clear;
        a.mapTruth += (vi >= 0.5) == clear;
      }
      if (diagnose && ((ve >= 0.5) != (vi >= 0.5))) {
        // Depth gap between the receiver and the nearest stored depth of its 2×2 taps, in texel footprints.
        glm::dvec3 t, b;
        manylight::orthonormalFrame(n, t, b);
        const glm::dvec3 local = toFrame(x - y, t, b, n);
        const double dist = glm::length(local);
        const glm::dvec2 uv = manylight::paraboloidFromDirection(local / dist);
        const glm::dvec2 texel = (uv * 0.5 + 0.5) * double(layout->tile) - 0.5;
        const glm::ivec2 origin = layout->origin(v);
        double nearest = 1e30;
        for (int j = 0; j < 4; ++j) {
          const glm::ivec2 tc = glm::clamp(glm::ivec2(glm::floor(texel)) + glm::ivec2(j & 1, j >> 1), glm::ivec2(0),
                                           glm::ivec2(layout->tile - 1));
          nearest = std::min(nearest, double(ismAtlas.at(origin.x + tc.x, origin.y + tc.y)) * far);
        }
        const double gap = (dist - nearest) / ism::texelFootprint(dist, uv, layout->tile);
        const double cosX = glm::dot(nx, glm::normalize(y - x));
        const int gb = gap < 2 ? 0 : gap < 4 ? 1 : gap < 8 ? 2 : gap < 16 ? 3 : 4;
        const int cb = cosX < 0.25 ? 0 : cosX < 0.5 ? 1 : 2;
        const int db = dist < 0.1 * far ? 0 : dist < 0.25 * far ? 1 : 2;
        const int rb = glm::dot(uv, uv) > 0.8 ? 1 : 0;
        (ve >= 0.5 ? a.falseGap : a.leakGap)[gb]++;
        (ve >= 0.5 ? a.falseCos : a.leakCos)[cb]++;
        (ve >= 0.5 ? a.falseDist : a.leakDist)[db]++;
        (ve >= 0.5 ? a.falseRim : a.leakRim)[rb]++;
        if (castDisagreements) {
          const bool blocked = !rays->clear(x, y);
          (ve >= 0.5 ? a.falseTruth : a.leakTruth)[blocked ? 1 : 0]++;
          static int printed = 0;
          if (ve >= 0.5 && !blocked && gap > 16 && printed < 12 && std::getenv("ML_ISM_PRINT")) {
            ++printed;
            const float hit = rays->bvh.rayCast(glm::vec3(y), glm::vec3((x - y) / glm::length(x - y)), 0, 1e-6f).first;
            std::printf("  phantom: vpl %d y (%.3f %.3f %.3f) n (%.2f %.2f %.2f) x (%.3f %.3f %.3f) nx (%.2f %.2f %.2f) "
                        "dist %.3f stored %.3f uv (%.3f %.3f) first hit y->x %.3f\n",
                        v, y.x, y.y, y.z, n.x, n.y, n.z, x.x, x.y, x.z, nx.x, nx.y, nx.z, dist, nearest, uv.x, uv.y,
                        double(hit));
          }
        }
      }
      a.same += (ve >= 0.5) == (vi >= 0.5);
      a.falseShadow += ve >= 0.5 && vi < 0.5;
      a.leak += ve < 0.5 && vi >= 0.5;
    }
  }
  double se = 0.0, si = 0.0;
  const ImageLayer& le = layer(exactImage, "indirect");
  const ImageLayer& li = layer(ismImage, "indirect");
  for (int yy = 0; yy < size.y; ++yy)
    for (int xx = 0; xx < size.x; ++xx)
      for (int c = 0; c < 3; ++c) {
        se += le.at(xx, yy, c);
        si += li.at(xx, yy, c);
      }
  a.energyRatio = si / se;
  return a;
}

TEST_F(IsmPassGpu, IsmVisibilityAgreesWithExactVisibilityOnCornellSpot) {
  const Scene scene = loadSceneFile(shippedScene("cornell_spot.json"));
  for (const std::string pullPush : {"true", "false"}) {
    const Agreement a = ismAgreement(scene, {40, 40}, 256, {"ism.pull_push=" + pullPush});
    const double fraction = double(a.same) / double(a.lookups);
    std::printf("cornell_spot, 256 VPLs, pull_push=%s: ISM = exact visibility in %ld of %ld lookups (%.2f %%); "
                "indirect energy ISM / exact %.4f\n",
                pullPush.c_str(), a.same, a.lookups, 100.0 * fraction, a.energyRatio);
    if (pullPush == "true") {
      // Measured 90.2 % (4096 points, 32² tiles): the maps' texels are wider than the hemicube's and the points
      // sparse; the errors are spread thinly, so the image is close (energy within a few per cent).
      EXPECT_GT(fraction, 0.87);
      EXPECT_NEAR(a.energyRatio, 1.0, 0.06);
    }
  }
}

TEST_F(IsmPassGpu, IsmVisibilityAgreesWithExactVisibilityOnCornellDense) {
  // 517k triangles: the exact maps of 64 VPLs take seconds on llvmpipe, the ISMs a fraction of that.
  const Scene scene = loadSceneFile(shippedScene("cornell_dense.json"));
  const Agreement a = ismAgreement(scene, {32, 32}, 64, {});
  const double fraction = double(a.same) / double(a.lookups);
  std::printf("cornell_dense, 64 VPLs: ISM = exact visibility in %ld of %ld lookups (%.2f %%; false shadow %.2f %%, "
              "leak %.2f %%); indirect energy ISM / exact %.4f\n",
              a.same, a.lookups, 100.0 * fraction, 100.0 * double(a.falseShadow) / double(a.lookups),
              100.0 * double(a.leak) / double(a.lookups), a.energyRatio);
  // Measured 73.3 % (4096 points; 78.7 % with 16384): pebbles of 2-7 cm and chips of 1-3.5 cm get a fraction of
  // a point each per map, so ISMs miss many small occluders (leaks) -- the known price of points; the energy of
  // the image stays within 5 %.
  EXPECT_GT(fraction, 0.70);
  EXPECT_NEAR(a.energyRatio, 1.0, 0.1);
}

// Micro-rendering (the micro pass) through the same lookup: its maps hold every surface, point-sampled, so it agrees
// with the exact maps far more often than the ISM's points do, at the same 32² tiles.
TEST_F(IsmPassGpu, MicroVisibilityAgreesWithExactVisibilityBetterThanIsm) {
  struct Case {
    const char* scene;
    glm::ivec2 size;
    int vpls;
    double minAgreement, minGain, energyTolerance;
    double truthGap;  // micro's agreement with ray casts at most this far below the exact maps' own
  };
  // Measured (2026-12-22, llvmpipe, micro.cut 1.5): cornell_spot 95.0 % (ISM 91.1 %), energy 0.993; cornell_dense
  // 86.3 % (ISM 73.9 %), energy 0.959. The rest is resolution: 32² paraboloid texels are about twice as wide as the
  // exact maps' hemicube texels, and the dense scene's pebbles are smaller than a texel (micro at 128² against exact
  // at 128²: 99.1 % on cornell_spot, 91.4 % on cornell_dense).
  // Against a ray cast from each receiver to each VPL (the visibility both approximate; 2026-12-25): micro 95.96 %
  // and the exact maps 96.91 % on cornell_spot; 85.79 % and 87.19 % on cornell_dense (its pebbles and chips below a
  // texel defeat both): the exact maps are maps too, so agreement with them cannot reach 100 %.
  for (const Case& c : {Case{"cornell_spot.json", {40, 40}, 256, 0.94, 0.025, 0.02, 0.012},
                        Case{"cornell_dense.json", {32, 32}, 64, 0.845, 0.10, 0.06, 0.025}}) {
    const Scene scene = loadSceneFile(shippedScene(c.scene));
    const Agreement m = ismAgreement(scene, c.size, c.vpls, {"vpl_gather.visibility=micro"}, true);
    const Agreement i = ismAgreement(scene, c.size, c.vpls, {});
    const double fm = double(m.same) / double(m.lookups), fi = double(i.same) / double(i.lookups);
    std::printf("%s, %d VPLs: micro = exact visibility in %.2f %% of %ld lookups (false shadow %.2f %%, leak %.2f %%; "
                "ISM %.2f %%); indirect energy micro / exact %.4f\n",
                c.scene, c.vpls, 100.0 * fm, m.lookups, 100.0 * double(m.falseShadow) / double(m.lookups),
                100.0 * double(m.leak) / double(m.lookups), 100.0 * fi, m.energyRatio);
    const double tm = double(m.mapTruth) / double(m.truthLookups), te = double(m.exactTruth) / double(m.truthLookups);
    std::printf("%s: against ray casts over the same %ld lookups: micro %.2f %%, exact maps %.2f %%\n", c.scene,
                m.truthLookups, 100.0 * tm, 100.0 * te);
    EXPECT_EQ(m.truthLookups, m.lookups);
    EXPECT_GT(tm, te - c.truthGap) << c.scene;
    EXPECT_GT(fm, c.minAgreement) << c.scene;
    EXPECT_GT(fm - fi, c.minGain) << c.scene;
    EXPECT_NEAR(m.energyRatio, 1.0, c.energyTolerance) << c.scene;
  }
}

}  // namespace
}  // namespace ml::gputest

namespace ml::gputest {
namespace {
// Tuning aid (not run by ctest; --gtest_also_run_disabled_tests): agreement for each settings list of
// ML_ISM_SWEEP ("k=v,k=v;k=v..."), on ML_ISM_SCENE (default cornell_spot.json) with ML_ISM_VPLS VPLs (128).
TEST_F(IsmPassGpu, DISABLED_SettingsSweep) {
  const char* env = std::getenv("ML_ISM_SCENE");
  const Scene scene = loadSceneFile(shippedScene(env ? env : "cornell_spot.json"));
  const char* vplsEnv = std::getenv("ML_ISM_VPLS");
  const int vpls = vplsEnv ? std::atoi(vplsEnv) : 128;
  std::string sweep = std::getenv("ML_ISM_SWEEP") ? std::getenv("ML_ISM_SWEEP") : "ism.depth_bias=2";
  size_t start = 0;
  while (start <= sweep.size()) {
    const size_t end = std::min(sweep.find(';', start), sweep.size());
    const std::string item = sweep.substr(start, end - start);
    std::vector<std::string> settings;
    size_t a = 0;
    while (a < item.size()) {
      const size_t b = std::min(item.find(',', a), item.size());
      settings.push_back(item.substr(a, b - a));
      a = b + 1;
    }
    const Agreement r = ismAgreement(scene, {32, 32}, vpls, settings, std::getenv("ML_ISM_TRUTH") != nullptr);
    std::printf("%s: agreement %.2f %% (false shadow %.2f %%, leak %.2f %%) energy %.4f\n", item.c_str(),
                100.0 * double(r.same) / double(r.lookups), 100.0 * double(r.falseShadow) / double(r.lookups),
                100.0 * double(r.leak) / double(r.lookups), r.energyRatio);
    if (r.truthLookups > 0)
      std::printf("%s: against ray casts: maps %.2f %%, exact maps %.2f %%\n", item.c_str(),
                  100.0 * double(r.mapTruth) / double(r.truthLookups),
                  100.0 * double(r.exactTruth) / double(r.truthLookups));
    if (std::getenv("ML_ISM_DIAGNOSE")) {
      auto row = [&](const char* what, const long* v, int n) {
        std::printf("  %-12s", what);
        for (int i = 0; i < n; ++i) std::printf(" %6.2f%%", 100.0 * double(v[i]) / double(r.lookups));
        std::printf("\n");
      };
      row("false gap", r.falseGap, 5);
      row("leak gap", r.leakGap, 5);
      row("false cos", r.falseCos, 3);
      row("leak cos", r.leakCos, 3);
      row("false dist", r.falseDist, 3);
      row("leak dist", r.leakDist, 3);
      row("false rim", r.falseRim, 2);
      row("leak rim", r.leakRim, 2);
      row("false truth", r.falseTruth, 2);
      row("leak truth", r.leakTruth, 2);
    }
    start = end + 1;
  }
}
}  // namespace
}  // namespace ml::gputest
