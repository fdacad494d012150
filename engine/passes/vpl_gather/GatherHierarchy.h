#pragma once
// vpl_gather's two accelerations (README, "Benchmark: the gather"), each a setting:
//  - GatherHierarchy: hierarchical shading [NW10] (adaptive multiresolution shading). A pyramid over the G-buffer
//    (level L: one texel per 2^L × 2^L block; mean position, mean normal and a normal cone; discontinuities found
//    per pixel) marks a block smooth when it is all geometry, holds no discontinuity and its normals are within a
//    tolerance. Coarse to fine, each level shades (over a compact work list: hier_need.frag appends, the gather
//    runs over the list, hier_scatter.frag puts results back) the smooth texels with no final ancestor, with a
//    one-texel ring for interpolation; a shaded texel whose light is not close to linear is split
//    (hier_split.frag, vpl_gather.hierarchical_refine). Then the levels are filled top-down (hier_fill.frag) and
//    each pixel takes its light from the filled level 1 on its own surface (hier_upsample.frag), or its own
//    shading at a discontinuity or where every level split.
//  - GatherCulling: exact per-tile culling (the clustering idea of [OBA12], made conservative). Per 16×16-pixel
//    tile the bounds of its positions (a box) and normals (a cone); a compute pass clears, per tile, the bit of
//    every VPL slot whose contribution is zero for every receiver within those bounds (GatherCullMath.h), and
//    the gather loops over the bits left. It changes no pixel beyond float rounding.
#include <string>

#include <glm/glm.hpp>

#include "gl/Program.h"
#include "gl/Resources.h"

namespace ml {

struct FrameContext;

// The tile side of the culling, in pixels; hierarchical levels go up to log2 of it, so that a block of any level
// lies inside one tile (its mean position inside the tile's box, its mean normal inside the tile's cone).
constexpr int kGatherCullTile = 16;
constexpr int kGatherMaxLevels = 4;

class GatherHierarchy {
 public:
  GatherHierarchy();
  bool reload();
  // (Re)allocates for the image size, the top level and whether interleaved sampling needs the blur targets.
  void resize(glm::ivec2 size, int top, bool blur);
  // The pyramid and the smooth flags (once per frame).
  void prepare(const FrameContext& c);
  // Per level, coarse to fine: the texels the level shades (blurRadius: extra texels for interleaved sampling's
  // blur, k/2), then the caller's gather (bindGatherLevel), the blur (k > 1), and (l >= 1) the refinement that
  // splits the texels whose light is not close to linear.
  void needLevel(const FrameContext& c, int l, int blurRadius);
  // Binds the level's mean positions and normals (at the G-buffer units), its work list and the compact target
  // (viewport set: as many texels as the level has), and sets the gather's uListWidth.
  void bindGatherLevel(int l, gl::Program& gather) const;
  // After the level's gather: its results from the compact target back to their texels of the level.
  void scatterLevel(int l);
  // Without hierarchical shading: a placeholder at the list's binding (the gather does not read it).
  void bindListPlaceholder(gl::Program& gather) const;
  void blurLevel(int l, int interleave, float depthTolerance, float cosNormalTolerance);
  void splitLevel(const FrameContext& c, int l, bool blurred);
  // After every level: the cascaded upsampling, levels top..1 (hier_fill.frag).
  void fillLevels(const FrameContext& c, bool blurred);
  int top() const { return mTop; }
  // Binds what hier_upsample.frag reads and uses it (the caller binds the outputs and draws).
  void bindUpsample(const FrameContext& c, bool blurred);

 private:
  // Binds the level pyramids (mean position, normal, smooth flags) and the shaded sums (raw, or blurred with
  // interleaving) at the hierarchy passes' units; returns the sums.
  const gl::Texture* bindLevelSources(bool blurred) const;
  glm::ivec2 mSize{0}, mPadded{0}, mCompactSize{0};
  int mTop = -1;
  bool mHasBlur = false;
  gl::Texture mPosition, mNormal, mSmooth, mNeed, mFinal, mRaw[3], mBlurred[3], mCompact[3],
      mFilled[3];
  std::vector<gl::Framebuffer> mBaseLevels, mSmoothLevels, mNeedLevels, mFinalLevels, mRawLevels, mBlurLevels,
      mFillLevels;
  gl::Framebuffer mCompactTarget;
  // Per level the count of texels to shade (ML_GATHER_LIST_LEVELS counts), then their packed coordinates.
  gl::Buffer mList, mListPlaceholder;
  gl::Program mBase, mReduce, mSmoothFlags, mNeedFlags, mBlur, mSplit, mUpsample, mScatter, mFill;
};

class GatherCulling {
 public:
  GatherCulling();
  bool reload();
  // (Re)allocates the tile bounds and the bit masks for the image size and the VPL slots.
  void resize(glm::ivec2 size, int slots);
  // Tile bounds from the G-buffer, then the bit masks from the VPL list.
  void build(const FrameContext& c, int slots);
  // Binds the masks and sets the gather's culling uniforms for a level (texels of 2^level pixels); on = false
  // binds a placeholder and turns the culling off.
  void bindGather(gl::Program& gather, bool on, int level) const;

 private:
  glm::ivec2 mSize{0}, mTiles{0};
  int mSlots = -1, mWords = 0;
  gl::Texture mMin, mMax, mCone;
  gl::Framebuffer mBoundsTarget;
  gl::Buffer mBits, mPlaceholder;
  gl::Program mBounds, mCull;
};

}  // namespace ml
