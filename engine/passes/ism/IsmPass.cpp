#include "passes/ism/IsmPass.h"

#include <algorithm>

#include "core/Error.h"
#include "gl/State.h"
#include "passes/common/VplSlots.h"
#include "passes/common/GpuScene.h"
#include "passes/common/Predicates.h"
#include "shared/Views.h"
#include "shared/Bindings.h"
#include "shared/Ism.h"
#include "shared/Vpl.h"

namespace ml {

namespace {
// Points per raster draw: bounds what one draw queues (llvmpipe bins a whole draw before rasterising it).
constexpr int kPointsPerDraw = 1 << 22;
int groups(int n, int size) { return (n + size - 1) / size; }
}  // namespace

PassDescriptor IsmPass::describe() {
  PassDescriptor d;
  d.name = "ism";
  d.summary = "imperfect shadow maps: each VPL splats its slice of a surface point set into its paraboloid tile, "
              "then pull-push fills the holes";
  d.create = [] { return std::make_unique<IsmPass>(); };
  d.registerSettings = [](PropertyRegistry& r, const PassRegistry&) { registerSettings(r); };
  d.enabled = [](const Scene& scene, const Settings& s) {
    return indirectLightEnabled(scene, s) && s.getEnum("vpl_gather.visibility") == "ism";
  };
  d.inputs = {{"vpl_sample.vpls", ResourceKind::Buffer, false, Access::Storage}};
  const SizeRule atlas = SizeRule::byPass("one ism.tile_size² tile per VPL, as square as fits GL_MAX_TEXTURE_SIZE");
  d.outputs = {
      {"ism.atlas", ResourceKind::Texture2D, gl::Format::RG32F, atlas,
       "after pull-push (depth, weight); the raw splat when ism.pull_push is off", std::nullopt,
       {{"ism_atlas", ML_VIEW_ATLAS_DEPTH, 'B', "the ISM atlas after pull-push"}}},
      {"ism.atlas_raw", ResourceKind::Texture2D, gl::Format::R32F, atlas,
       "the splat: distance / scene diameter, 1 where empty (Depth32F when ism.splat = raster)", std::nullopt,
       {{"ism_atlas_raw", ML_VIEW_ATLAS_DEPTH, 'B', "the ISM atlas as splatted"}}},
  };
  return d;
}

void IsmPass::registerSettings(PropertyRegistry& r) {
  r.addInt("ism.points_per_map", 4096, 1024, 16384, "points", "surface points splatted into each VPL's map");
  r.addInt("ism.tile_size", 32, 16, 128, "texels", "width and height of each VPL's paraboloid map (a power of two)");
  r.addEnum("ism.splat", "compute", {"compute", "raster"},
            "how points reach the atlas: 1-pixel points with the depth test, or a compute shader with atomicMin");
  r.addBool("ism.pull_push", true, "fill the maps' holes by pull-push (off: the raw splat is looked up)");
  r.addFloat("ism.depth_bias", 1.5, 0.0, 64.0, "texels",
             "subtracted from the receiver's distance to the VPL, in paraboloid texel footprints at the receiver "
             "(4 d / (tile (1 + |uv|²)) m), times 1 / cos θ of the receiver (at most 4)");
  r.addFloat("ism.normal_offset", 0.5, 0.0, 64.0, "texels",
             "receiver moved along its normal by this many paraboloid texel footprints before the lookup");
  r.addInt("ism.seed", 1, 0, 2147483647, "", "seed of the surface point set");
}

IsmPass::IsmPass()
    : mSplatRaster({{gl::Stage::Vertex, "passes/ism/splat.vert"}, {gl::Stage::Fragment, "passes/ism/splat.frag"}}, "",
                   "ism splat (raster)"),
      mSplatCompute({{gl::Stage::Compute, "passes/ism/splat.comp"}}, "", "ism splat (compute)") {}

bool IsmPass::reloadShaders() {
  bool ok = mSplatRaster.reload();
  ok = mSplatCompute.reload() && ok;
  return mAtlas.reloadShaders() && ok;
}

void IsmPass::updatePositions(const TriangleSoup& moved) {
  const std::vector<glm::vec4> positions = mPointSet.worldPositions(moved);
  if (positions.empty()) return;
  mPoints.update(0, positions.size() * sizeof(glm::vec4), positions.data());
}

void IsmPass::sceneMoved(const FrameContext& c, const SceneChanges& changes) {
  if (!changes.objects || mPointsPerMap == 0) return;
  // The same triangles and barycentrics, at the objects' new places.
  mSoup = TriangleSoup::fromScene(c.scene);
  updatePositions(mSoup);
}

void IsmPass::setup(const FrameContext& c) {
  const int vpls = vplSlots(c.scene, c.settings);
  const int tile = c.settings.getInt("ism.tile_size");
  const int pointsPerMap = c.settings.getInt("ism.points_per_map");
  const bool compute = c.settings.getEnum("ism.splat") == "compute";
  const uint32_t seed = uint32_t(c.settings.getInt("ism.seed"));
  checkTileSize(tile, "ism.tile_size");

  if (mScene != &c.scene) {
    mScene = &c.scene;
    mSoup = TriangleSoup::fromScene(c.scene);
    mPointsPerMap = 0;  // rebuild the point set
  }
  const int slices = std::max(1, std::min(vpls, kMaxIsmPoints / pointsPerMap));
  if (pointsPerMap != mPointsPerMap || slices != mPointSet.slices() || seed != mSeed) {
    mPointSet = IsmPointSet::build(mSoup, pointsPerMap, slices, seed);
    std::vector<glm::vec4> positions = mPointSet.worldPositions(mSoup);
    if (positions.empty()) positions.assign(size_t(pointsPerMap), glm::vec4(0.0f, 0.0f, 0.0f, 1.0f));
    mPoints = gl::Buffer(positions.size() * sizeof(glm::vec4), positions.data(), "ism points");
    mPointsPerMap = pointsPerMap;
    mSeed = seed;
  }

  if (vpls != mVpls || tile != mAtlas.layout().tile || compute != mCompute || !mAtlas.allocated()) {
    mAtlas.allocate(checkedAtlasLayout(vpls, tile, "ism.tile_size"), compute, "ism");
    mVpls = vpls;
    mCompute = compute;
  }
  c.resources.put("ism.atlas_raw", &mAtlas.raw());
  c.resources.put("ism.atlas", &mAtlas.atlas(c.settings.getBool("ism.pull_push")));
}

void IsmPass::splatRaster(const FrameContext& c, int vpls) {
  const ism::AtlasLayout& layout = mAtlas.layout();
  mAtlas.rawFramebuffer().bind();
  gl::clearDepth(mAtlas.rawFramebuffer(), 1.0f);
  gl::setViewport(0, 0, layout.width(), layout.height());
  gl::setDepth(gl::DepthTest::Less, true);
  mSplatRaster.use();
  mSplatRaster.set("uPointsPerMap", mPointsPerMap);
  mSplatRaster.set("uSlices", mPointSet.slices());
  mSplatRaster.set("uTile", layout.tile);
  mSplatRaster.set("uColumns", layout.columns);
  mSplatRaster.set("uAtlasSize", glm::vec2(layout.width(), layout.height()));
  mSplatRaster.set("uFar", c.gpuScene.diameter());
  const int vplsPerDraw = std::max(1, kPointsPerDraw / mPointsPerMap);
  for (int first = 0; first < vpls; first += vplsPerDraw) {
    mSplatRaster.set("uFirstVpl", first);
    gl::drawPoints(std::min(vplsPerDraw, vpls - first) * mPointsPerMap, 1.0f);
  }
  gl::setDepth(gl::DepthTest::Off, true);
}

void IsmPass::splatCompute(const FrameContext& c, int vpls) {
  const ism::AtlasLayout& layout = mAtlas.layout();
  mAtlas.bindSplatBuffer();
  mSplatCompute.use();
  mSplatCompute.set("uPointsPerMap", mPointsPerMap);
  mSplatCompute.set("uSlices", mPointSet.slices());
  mSplatCompute.set("uTile", layout.tile);
  mSplatCompute.set("uColumns", layout.columns);
  mSplatCompute.set("uAtlasWidth", layout.width());
  mSplatCompute.set("uFar", c.gpuScene.diameter());
  mSplatCompute.set("uFirstVpl", 0);
  gl::dispatchCompute(groups(mPointsPerMap, ML_ISM_SPLAT_GROUP), vpls, 1);
  mAtlas.resolve();
}

void IsmPass::execute(const FrameContext& c) {
  const int vpls = mVpls;
  c.resources.getBuffer("vpl_sample.vpls").bindStorage(ML_BINDING_VPLS);
  mPoints.bindStorage(ML_BINDING_ISM_POINTS);
  if (mCompute) splatCompute(c, vpls);
  else splatRaster(c, vpls);
  if (c.settings.getBool("ism.pull_push")) mAtlas.pullPush();
}

}  // namespace ml
