#include "passes/micro/MicroPass.h"

#include <algorithm>

#include "core/Error.h"
#include "core/Log.h"
#include "gl/State.h"
#include "passes/common/GpuScene.h"
#include "passes/common/Predicates.h"
#include "passes/common/VplSlots.h"
#include "shared/Bindings.h"
#include "shared/Micro.h"
#include "shared/Views.h"

namespace ml {

PassDescriptor MicroPass::describe() {
  PassDescriptor d;
  d.name = "micro";
  d.summary = "micro-rendering: each VPL's paraboloid map splatted from a cut through a point hierarchy of all "
              "surfaces, then pull-push";
  d.create = [] { return std::make_unique<MicroPass>(); };
  d.registerSettings = [](PropertyRegistry& r, const PassRegistry&) { registerSettings(r); };
  d.enabled = [](const Scene& scene, const Settings& s) {
    return indirectLightEnabled(scene, s) && s.getEnum("vpl_gather.visibility") == "micro";
  };
  d.inputs = {{"vpl_sample.vpls", ResourceKind::Buffer, false, Access::Storage}};
  const SizeRule atlas = SizeRule::byPass("one micro.tile_size² tile per VPL, as square as fits GL_MAX_TEXTURE_SIZE");
  d.outputs = {
      {"micro.atlas", ResourceKind::Texture2D, gl::Format::RG32F, atlas,
       "after pull-push (depth, footprint); the raw splat when micro.pull_push is off", std::nullopt,
       {{"micro_atlas", ML_VIEW_ATLAS_DEPTH, 'B', "the micro-rendered atlas after pull-push"}}},
      {"micro.atlas_raw", ResourceKind::Texture2D, gl::Format::R32F, atlas,
       "the splat of the cut: distance / scene diameter, 1 where empty", std::nullopt,
       {{"micro_atlas_raw", ML_VIEW_ATLAS_DEPTH, 'B', "the micro-rendered atlas as splatted"}}},
  };
  return d;
}

void MicroPass::registerSettings(PropertyRegistry& r) {
  r.addInt("micro.tile_size", 32, 16, 128, "texels", "width and height of each VPL's paraboloid map (a power of two)");
  r.addFloat("micro.leaf_size", 1.0 / 128.0, 1.0 / 4096.0, 0.25, "× scene diameter",
             "longest side of the sub-triangles whose discs are the hierarchy's leaves (grown until at most 4M "
             "leaves)");
  r.addFloat("micro.cut", 1.5, 0.125, 8.0, "texels",
             "an inner node whose bounding sphere spans at most this many texels of a VPL's map (half as many for a "
             "thick one) is splatted whole");
  r.addBool("micro.pull_push", true, "fill the maps' remaining holes by pull-push (off: the raw splat is looked up)");
  r.addFloat("micro.depth_bias", 1.5, 0.0, 64.0, "texels",
             "as ism.depth_bias: subtracted from the receiver's distance, in paraboloid texel footprints, slope-scaled");
  r.addFloat("micro.normal_offset", 0.5, 0.0, 64.0, "texels",
             "receiver moved along its normal by this many paraboloid texel footprints before the lookup");
  r.addEnum("micro.traversal", "fragment", {"fragment", "compute"},
            "the cut traversal as fragment work (one fragment per subtree root and VPL of a grid, colour writes off) "
            "or as a compute dispatch: the same maps, bit for bit");
  r.addInt("micro.roots", 512, 1, 65536, "",
           "subtrees of the hierarchy traversed in parallel for each VPL (one invocation each)");
}

MicroPass::MicroPass()
    : mSplat({{gl::Stage::Compute, "passes/micro/splat.comp"}}, "", "micro splat"),
      mSplatFragment({{gl::Stage::Vertex, "common/fullscreen.vert"}, {gl::Stage::Fragment, "passes/micro/splat.frag"}},
                     "", "micro splat (fragment)") {}

bool MicroPass::reloadShaders() {
  const bool ok = mSplat.reload() && mSplatFragment.reload();
  return mAtlas.reloadShaders() && ok;
}

void MicroPass::sceneMoved(const FrameContext& c, const SceneChanges& changes) {
  if (changes.objects && mHierarchy.built()) updatePositions(TriangleSoup::fromScene(c.scene));
}

void MicroPass::updatePositions(const TriangleSoup& moved) { mHierarchy.refit(moved); }

void MicroPass::setup(const FrameContext& c) {
  const int vpls = vplSlots(c.scene, c.settings);
  const int tile = c.settings.getInt("micro.tile_size");
  checkTileSize(tile, "micro.tile_size");
  const float leafSize = float(c.settings.getFloat("micro.leaf_size")) * c.gpuScene.diameter();
  const int roots = c.settings.getInt("micro.roots");
  mHierarchy.ensure(c.scene, leafSize, roots, "micro");
  if (vpls != mVpls || tile != mAtlas.layout().tile || !mAtlas.allocated()) {
    mAtlas.allocate(checkedAtlasLayout(vpls, tile, "micro.tile_size"), true, "micro");
    mVpls = vpls;
  }
  c.resources.put("micro.atlas_raw", &mAtlas.raw());
  c.resources.put("micro.atlas", &mAtlas.atlas(c.settings.getBool("micro.pull_push")));
}

void MicroPass::execute(const FrameContext& c) {
  const ism::AtlasLayout& layout = mAtlas.layout();
  const int roots = mHierarchy.roots();
  c.resources.getBuffer("vpl_sample.vpls").bindStorage(ML_BINDING_VPLS);
  mHierarchy.bind();
  mAtlas.bindSplatBuffer();
  const bool fragment = c.settings.getEnum("micro.traversal") == "fragment";
  gl::Program& program = fragment ? mSplatFragment : mSplat;
  if (roots > 0) {
    program.use();
    program.set("uRoots", roots);
    program.set("uTile", layout.tile);
    program.set("uColumns", layout.columns);
    program.set("uAtlasWidth", layout.width());
    program.set("uFar", c.gpuScene.diameter());
    program.set("uCut", float(c.settings.getFloat("micro.cut")));
  }
  if (roots > 0 && !fragment) {
    gl::dispatchCompute((roots + ML_MICRO_GROUP - 1) / ML_MICRO_GROUP, mVpls, 1);
  } else if (roots > 0) {
    // Each VPL takes rowsPerVpl rows of at most kGridSide roots; a draw covers at most kGridSide rows.
    constexpr int kGridSide = 4096;
    const int columns = std::min(roots, kGridSide);
    const int rowsPerVpl = (roots + columns - 1) / columns;
    const int vplsPerDraw = std::min(mVpls, std::max(1, kGridSide / rowsPerVpl));
    const int rows = vplsPerDraw * rowsPerVpl;
    if (mGrid.width() != columns || mGrid.height() != rows) {
      mGrid = gl::Texture(gl::Format::R16F, columns, rows, 0, gl::Filter::Nearest, "micro traversal grid");
      mGridTarget = gl::Framebuffer("micro traversal grid");
      mGridTarget.attach(mGrid, 0);
      mGridTarget.finish(1, "micro traversal grid");
    }
    mGridTarget.bind();
    gl::setDepth(gl::DepthTest::Off, false);
    gl::setCull(gl::Cull::None);
    gl::setColorWrite(false);
    program.set("uGridColumns", columns);
    program.set("uRowsPerVpl", rowsPerVpl);
    for (int first = 0; first < mVpls; first += vplsPerDraw) {
      gl::setViewport(0, 0, columns, std::min(vplsPerDraw, mVpls - first) * rowsPerVpl);
      program.set("uVplOffset", first);
      gl::drawFullscreenTriangle();
    }
    gl::setColorWrite(true);
  }
  mAtlas.resolve();
  if (c.settings.getBool("micro.pull_push")) mAtlas.pullPush();
}

}  // namespace ml
