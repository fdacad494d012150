#include "passes/vpl_gather/GatherHierarchy.h"

#include <algorithm>
#include <cmath>
#include <initializer_list>

#include "core/Error.h"
#include "gl/State.h"
#include "passes/Pass.h"
#include "passes/vpl_gather/GatherCullMath.h"
#include "shared/Bindings.h"

namespace ml {

namespace {

// A framebuffer drawing level l of the given pyramids, one attachment each.
gl::Framebuffer levelTarget(const std::string& label, std::initializer_list<const gl::Texture*> pyramids, int l) {
  gl::Framebuffer fb(label + " level " + std::to_string(l));
  int i = 0;
  for (const gl::Texture* t : pyramids) fb.attachLevel(*t, i++, l);
  fb.finish(i, label);
  return fb;
}

int roundUpTo(int v, int multiple) { return (v + multiple - 1) / multiple * multiple; }

float cosTolerance(const FrameContext& c) {
  return float(std::cos(glm::radians(double(c.settings.getFloat("vpl_gather.hierarchical_normal_tolerance_deg")))));
}

gl::Program fullscreen(const char* fragment, const char* label) {
  return gl::Program({{gl::Stage::Vertex, "common/fullscreen.vert"}, {gl::Stage::Fragment, fragment}}, "", label);
}

}  // namespace

GatherHierarchy::GatherHierarchy()
    : mBase(fullscreen("passes/vpl_gather/hier_base.frag", "vpl_gather hierarchy level 0")),
      mReduce(fullscreen("passes/vpl_gather/hier_reduce.frag", "vpl_gather hierarchy reduce")),
      mSmoothFlags(fullscreen("passes/vpl_gather/hier_smooth.frag", "vpl_gather hierarchy smooth")),
      mNeedFlags(fullscreen("passes/vpl_gather/hier_need.frag", "vpl_gather hierarchy need")),
      mBlur(fullscreen("passes/vpl_gather/hier_blur.frag", "vpl_gather hierarchy blur")),
      mSplit(fullscreen("passes/vpl_gather/hier_split.frag", "vpl_gather hierarchy split")),
      mUpsample(fullscreen("passes/vpl_gather/hier_upsample.frag", "vpl_gather hierarchy upsample")),
      mScatter(fullscreen("passes/vpl_gather/hier_scatter.frag", "vpl_gather hierarchy scatter")),
      mFill(fullscreen("passes/vpl_gather/hier_fill.frag", "vpl_gather hierarchy fill")) {
  const std::vector<uint32_t> zeros(ML_GATHER_LIST_LEVELS + 4, 0u);
  mListPlaceholder = gl::Buffer(zeros.size() * sizeof(uint32_t), zeros.data(), "vpl_gather.list_placeholder");
}

bool GatherHierarchy::reload() {
  bool ok = mBase.reload();
  ok = mReduce.reload() && ok;
  ok = mSmoothFlags.reload() && ok;
  ok = mNeedFlags.reload() && ok;
  ok = mBlur.reload() && ok;
  ok = mSplit.reload() && ok;
  ok = mScatter.reload() && ok;
  ok = mFill.reload() && ok;
  return mUpsample.reload() && ok;
}

void GatherHierarchy::resize(glm::ivec2 size, int top, bool blur) {
  if (size == mSize && top == mTop && blur == mHasBlur) return;
  mSize = size;
  mTop = top;
  mHasBlur = blur;
  const int multiple = 1 << top;
  mPadded = {roundUpTo(size.x, multiple), roundUpTo(size.y, multiple)};
  // The compact target of the work lists: 4×4 blocks of consecutive entries (common/compact.glsl).
  mCompactSize = {roundUpTo(mPadded.x, ML_COMPACT_BLOCK), roundUpTo(mPadded.y, ML_COMPACT_BLOCK)};
  const int levels = top + 1;
  auto pyramid = [&](gl::Format f, const std::string& label) {
    return gl::Texture::createMipmapped2D(f, mPadded.x, mPadded.y, levels, "vpl_gather.hierarchy." + label);
  };
  mPosition = pyramid(gl::Format::RGBA32F, "position");
  mNormal = pyramid(gl::Format::RGBA32F, "normal");
  mSmooth = pyramid(gl::Format::R16F, "smooth");
  mNeed = pyramid(gl::Format::RG32F, "place");
  mFinal = pyramid(gl::Format::R16F, "final");
  const char* names[3] = {"bounded", "residual", "emitter"};
  for (int i = 0; i < 3; ++i) {
    mRaw[i] = pyramid(gl::Format::RGBA32F, std::string("raw_") + names[i]);
    mBlurred[i] = blur ? pyramid(gl::Format::RGBA32F, std::string("blurred_") + names[i]) : gl::Texture();
    mFilled[i] = pyramid(gl::Format::RGBA32F, std::string("filled_") + names[i]);
  }
  mCompactTarget = gl::Framebuffer("vpl_gather compact");
  for (int i = 0; i < 3; ++i) {
    mCompact[i] = gl::Texture(gl::Format::RGBA32F, mCompactSize.x, mCompactSize.y, 0, gl::Filter::Nearest,
                              std::string("vpl_gather.hierarchy.compact_") + names[i]);
    mCompactTarget.attach(mCompact[i], i);
  }
  mCompactTarget.finish(3, "vpl_gather compact");
  mList = gl::Buffer((size_t(ML_GATHER_LIST_LEVELS) + size_t(mPadded.x) * size_t(mPadded.y)) * sizeof(uint32_t),
                     nullptr, "vpl_gather.list");
  mBaseLevels.clear();
  mSmoothLevels.clear();
  mNeedLevels.clear();
  mFinalLevels.clear();
  mRawLevels.clear();
  mBlurLevels.clear();
  mFillLevels.clear();
  for (int l = 0; l < levels; ++l) {
    // Level 0 also writes the pixels' discontinuity flags (the smooth flags of level 0).
    mBaseLevels.push_back(l == 0 ? levelTarget("vpl_gather hierarchy", {&mPosition, &mNormal, &mSmooth}, 0)
                                 : levelTarget("vpl_gather hierarchy", {&mPosition, &mNormal}, l));
    mSmoothLevels.push_back(levelTarget("vpl_gather smooth", {&mSmooth}, l));
    mNeedLevels.push_back(levelTarget("vpl_gather need", {&mNeed}, l));
    mFinalLevels.push_back(levelTarget("vpl_gather final", {&mFinal}, l));
    mRawLevels.push_back(levelTarget("vpl_gather raw", {&mRaw[0], &mRaw[1], &mRaw[2]}, l));
    mFillLevels.push_back(levelTarget("vpl_gather filled", {&mFilled[0], &mFilled[1], &mFilled[2]}, l));
    if (blur) mBlurLevels.push_back(levelTarget("vpl_gather blurred", {&mBlurred[0], &mBlurred[1], &mBlurred[2]}, l));
  }
}

void GatherHierarchy::prepare(const FrameContext& c) {
  const float normalTolerance =
      float(glm::radians(double(c.settings.getFloat("vpl_gather.hierarchical_normal_tolerance_deg"))));
  const float depthTolerance = c.settings.getFloat("vpl_gather.hierarchical_depth_tolerance");
  const uint32_t zeros[ML_GATHER_LIST_LEVELS] = {};
  mList.update(0, sizeof(zeros), zeros);
  // Level 0 from the G-buffer.
  c.resources.get("gbuffer.position").bind(ML_UNIT_GBUFFER_POSITION);
  c.resources.get("gbuffer.normal").bind(ML_UNIT_GBUFFER_NORMAL);
  mBaseLevels[0].bind();
  gl::setViewport(0, 0, mPadded.x, mPadded.y);
  mBase.use();
  mBase.set("uImageSize", mSize);
  mBase.set("uCosNormalTolerance", std::cos(normalTolerance));
  mBase.set("uDepthTolerance", depthTolerance);
  gl::drawFullscreenTriangle();
  // Levels 1..top: each from the one below, which is the only level the sources expose while it is drawn.
  mReduce.use();
  mPosition.bind(ML_UNIT_GATHER_LEVEL_POSITION);
  mNormal.bind(ML_UNIT_GATHER_LEVEL_NORMAL);
  for (int l = 1; l <= mTop; ++l) {
    mPosition.setLevelRange(l - 1, l - 1);
    mNormal.setLevelRange(l - 1, l - 1);
    mBaseLevels[size_t(l)].bind();
    gl::setViewport(0, 0, mPadded.x >> l, mPadded.y >> l);
    gl::drawFullscreenTriangle();
  }
  mPosition.setLevelRange(0, mTop);
  mNormal.setLevelRange(0, mTop);
  // Smooth flags of levels 1..top.
  mSmoothFlags.use();
  mSmoothFlags.set("uImageSize", mSize);
  mSmoothFlags.set("uNormalTolerance", normalTolerance);
  for (int l = 1; l <= mTop; ++l) {
    mSmoothFlags.set("uLevel", l);
    mSmoothLevels[size_t(l)].bind();
    gl::setViewport(0, 0, mPadded.x >> l, mPadded.y >> l);
    gl::drawFullscreenTriangle();
  }
}

void GatherHierarchy::needLevel(const FrameContext&, int l, int blurRadius) {
  mSmooth.bind(ML_UNIT_GATHER_SMOOTH);
  mFinal.bind(ML_UNIT_GATHER_FINAL);
  mNeedFlags.use();
  mNeedFlags.set("uImageSize", mSize);
  mNeedFlags.set("uTop", mTop);
  mNeedFlags.set("uLevel", l);
  mNeedFlags.set("uRadius", (l > 0 ? 1 : 0) + blurRadius);
  mNeedFlags.set("uListWidth", mCompactSize.x);
  mList.bindStorage(ML_BINDING_GATHER_LIST);
  mNeedLevels[size_t(l)].bind();
  gl::setViewport(0, 0, mPadded.x >> l, mPadded.y >> l);
  gl::drawFullscreenTriangle();
  gl::memoryBarrier(gl::kBarrierStorage);
}

const gl::Texture* GatherHierarchy::bindLevelSources(bool blurred) const {
  const gl::Texture* source = blurred ? mBlurred : mRaw;
  mPosition.bind(ML_UNIT_GATHER_LEVEL_POSITION);
  mNormal.bind(ML_UNIT_GATHER_LEVEL_NORMAL);
  mSmooth.bind(ML_UNIT_GATHER_SMOOTH);
  source[0].bind(ML_UNIT_GATHER_BOUNDED);
  source[1].bind(ML_UNIT_GATHER_RESIDUAL);
  source[2].bind(ML_UNIT_GATHER_EMITTER);
  return source;
}

void GatherHierarchy::splitLevel(const FrameContext& c, int l, bool blurred) {
  bindLevelSources(blurred);
  mSplit.use();
  mSplit.set("uImageSize", mSize);
  mSplit.set("uLevel", l);
  mSplit.set("uRefine", c.settings.getFloat("vpl_gather.hierarchical_refine"));
  mSplit.set("uCosNormalTolerance", cosTolerance(c));
  mSplit.set("uDepthTolerance", c.settings.getFloat("vpl_gather.hierarchical_depth_tolerance"));
  mFinalLevels[size_t(l)].bind();
  gl::setViewport(0, 0, mPadded.x >> l, mPadded.y >> l);
  gl::drawFullscreenTriangle();
}

void GatherHierarchy::bindGatherLevel(int l, gl::Program& gather) const {
  mPosition.bind(ML_UNIT_GBUFFER_POSITION);
  mNormal.bind(ML_UNIT_GBUFFER_NORMAL);
  mList.bindStorage(ML_BINDING_GATHER_LIST);
  gather.set("uListWidth", mCompactSize.x);
  mCompactTarget.bind();
  // Enough rows of blocks of the compact target for every texel of the level; fragments past the list's count
  // return.
  const long texels = long(mPadded.x >> l) * long(mPadded.y >> l), perRow = long(mCompactSize.x) * ML_COMPACT_BLOCK;
  gl::setViewport(0, 0, mCompactSize.x, int((texels + perRow - 1) / perRow) * ML_COMPACT_BLOCK);
}

void GatherHierarchy::scatterLevel(int l) {
  mCompact[0].bind(ML_UNIT_GATHER_BOUNDED);
  mCompact[1].bind(ML_UNIT_GATHER_RESIDUAL);
  mCompact[2].bind(ML_UNIT_GATHER_EMITTER);
  mNeed.bind(ML_UNIT_GATHER_NEED);
  mScatter.use();
  mScatter.set("uLevel", l);
  mRawLevels[size_t(l)].bind();
  gl::setViewport(0, 0, mPadded.x >> l, mPadded.y >> l);
  gl::drawFullscreenTriangle();
}

void GatherHierarchy::bindListPlaceholder(gl::Program& gather) const {
  mListPlaceholder.bindStorage(ML_BINDING_GATHER_LIST);
  gather.set("uListWidth", 1);
}

void GatherHierarchy::blurLevel(int l, int interleave, float depthTolerance, float cosNormalTolerance) {
  if (!mHasBlur) throw RuntimeError("vpl_gather: the hierarchy's blur targets were not allocated");
  mPosition.bind(ML_UNIT_GATHER_LEVEL_POSITION);
  mNormal.bind(ML_UNIT_GATHER_LEVEL_NORMAL);
  mRaw[0].bind(ML_UNIT_GATHER_BOUNDED);
  mRaw[1].bind(ML_UNIT_GATHER_RESIDUAL);
  mRaw[2].bind(ML_UNIT_GATHER_EMITTER);
  mBlur.use();
  mBlur.set("uInterleave", interleave);
  mBlur.set("uDepthTolerance", depthTolerance);
  mBlur.set("uCosNormalTolerance", cosNormalTolerance);
  mBlur.set("uLevel", l);
  mBlurLevels[size_t(l)].bind();
  gl::setViewport(0, 0, mPadded.x >> l, mPadded.y >> l);
  gl::drawFullscreenTriangle();
}

void GatherHierarchy::fillLevels(const FrameContext& c, bool blurred) {
  const gl::Texture* source = bindLevelSources(blurred);
  mFill.use();
  mFill.set("uImageSize", mSize);
  mFill.set("uTop", mTop);
  mFill.set("uCosNormalTolerance", cosTolerance(c));
  mFill.set("uDepthTolerance", c.settings.getFloat("vpl_gather.hierarchical_depth_tolerance"));
  const unsigned units[3] = {ML_UNIT_SOURCE, ML_UNIT_SOURCE_2, ML_UNIT_GATHER_TILE_MIN};
  for (int l = mTop; l >= 1; --l) {
    for (int i = 0; i < 3; ++i) {
      // The level above as the pyramid's only level while level l is drawn (at the top: not read).
      const gl::Texture& above = l < mTop ? mFilled[i] : source[i];
      if (l < mTop) mFilled[i].setLevelRange(l + 1, l + 1);
      above.bind(units[i]);
    }
    mFill.set("uLevel", l);
    mFillLevels[size_t(l)].bind();
    gl::setViewport(0, 0, mPadded.x >> l, mPadded.y >> l);
    gl::drawFullscreenTriangle();
  }
  for (int i = 0; i < 3; ++i) mFilled[i].setLevelRange(0, mTop);
}

void GatherHierarchy::bindUpsample(const FrameContext& c, bool blurred) {
  bindLevelSources(blurred);
  mFilled[0].bind(ML_UNIT_SOURCE);
  mFilled[1].bind(ML_UNIT_SOURCE_2);
  mFilled[2].bind(ML_UNIT_GATHER_TILE_MIN);
  c.resources.get("gbuffer.position").bind(ML_UNIT_GBUFFER_POSITION);
  c.resources.get("gbuffer.normal").bind(ML_UNIT_GBUFFER_NORMAL);
  c.resources.get("gbuffer.albedo").bind(ML_UNIT_GBUFFER_ALBEDO);
  mUpsample.use();
  mUpsample.set("uTop", mTop);
  mUpsample.set("uCosNormalTolerance", cosTolerance(c));
  mUpsample.set("uDepthTolerance", c.settings.getFloat("vpl_gather.hierarchical_depth_tolerance"));
}

GatherCulling::GatherCulling()
    : mPlaceholder(16, nullptr, "vpl_gather.cull_placeholder"),
      mBounds({{gl::Stage::Vertex, "common/fullscreen.vert"},
               {gl::Stage::Fragment, "passes/vpl_gather/tile_bounds.frag"}},
              "", "vpl_gather tile bounds"),
      mCull({{gl::Stage::Compute, "passes/vpl_gather/cull.comp"}}, "", "vpl_gather cull") {}

bool GatherCulling::reload() { return mBounds.reload() && mCull.reload(); }

void GatherCulling::resize(glm::ivec2 size, int slots) {
  slots = std::max(slots, 1);
  if (size != mSize) {
    mSize = size;
    mTiles = (size + (kGatherCullTile - 1)) / kGatherCullTile;
    auto target = [&](const char* label) {
      return gl::Texture(gl::Format::RGBA32F, mTiles.x, mTiles.y, 0, gl::Filter::Nearest, label);
    };
    mMin = target("vpl_gather.tile_min");
    mMax = target("vpl_gather.tile_max");
    mCone = target("vpl_gather.tile_cone");
    mBoundsTarget = gl::Framebuffer("vpl_gather tile bounds");
    mBoundsTarget.attach(mMin, 0);
    mBoundsTarget.attach(mMax, 1);
    mBoundsTarget.attach(mCone, 2);
    mBoundsTarget.finish(3, "vpl_gather tile bounds");
    mSlots = -1;
  }
  if (slots != mSlots) {
    mSlots = slots;
    mWords = cullWords(slots);
    mBits = gl::Buffer(size_t(mTiles.x) * size_t(mTiles.y) * size_t(mWords) * sizeof(uint32_t), nullptr,
                       "vpl_gather.cull_bits");
  }
}

void GatherCulling::build(const FrameContext& c, int slots) {
  resize(mSize, slots);
  c.resources.get("gbuffer.position").bind(ML_UNIT_GBUFFER_POSITION);
  c.resources.get("gbuffer.normal").bind(ML_UNIT_GBUFFER_NORMAL);
  mBoundsTarget.bind();
  gl::setViewport(0, 0, mTiles.x, mTiles.y);
  mBounds.use();
  mBounds.set("uImageSize", mSize);
  mBounds.set("uTileSize", kGatherCullTile);
  gl::drawFullscreenTriangle();
  gl::memoryBarrier(gl::kBarrierTextureFetch);
  mMin.bind(ML_UNIT_GATHER_TILE_MIN);
  mMax.bind(ML_UNIT_GATHER_TILE_MAX);
  mCone.bind(ML_UNIT_GATHER_TILE_CONE);
  mBits.bindStorage(ML_BINDING_GATHER_CULL);
  mCull.use();
  mCull.set("uCount", slots);
  mCull.set("uWords", mWords);
  mCull.set("uTilesX", mTiles.x);
  mCull.set("uTiles", mTiles.x * mTiles.y);
  gl::dispatchCompute((mWords + 63) / 64, mTiles.x * mTiles.y, 1);
  gl::memoryBarrier(gl::kBarrierStorage);
}

void GatherCulling::bindGather(gl::Program& gather, bool on, int level) const {
  (on ? mBits : mPlaceholder).bindStorage(ML_BINDING_GATHER_CULL);
  gather.set("uCull", on ? 1 : 0);
  gather.set("uCullWords", on ? mWords : 0);
  gather.set("uCullTilesX", mTiles.x);
  int shift = 0;
  while ((1 << shift) < kGatherCullTile) ++shift;
  gather.set("uCullTileShift", shift - level);
}

}  // namespace ml
