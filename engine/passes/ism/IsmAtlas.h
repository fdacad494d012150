#pragma once
// The atlas of paraboloid depth maps that ism (imperfect shadow maps) and micro (micro-rendering) both fill, one
// tile per VPL (glsl/common/ism.glsl's layout): the raw splat — a Depth32F target for raster splats, or an atomicMin
// buffer of float bits resolved into an R32F texture — and the pull-push pyramid that fills its holes. The passes
// only decide what lands in the raw splat; the gather looks up the result the same way for both.
#include <string>
#include <vector>

#include "gl/Program.h"
#include "gl/Resources.h"
#include "passes/ism/IsmMath.h"

namespace ml {

// The setting `tileKey` (ism.tile_size, micro.tile_size) checked: a power of two, or an InputError naming it.
void checkTileSize(int tile, const std::string& tileKey);
// The layout of `vpls` maps of `tile` texels within GL_MAX_TEXTURE_SIZE, or an InputError naming `tileKey`.
ism::AtlasLayout checkedAtlasLayout(int vpls, int tile, const std::string& tileKey);

class IsmAtlas {
 public:
  IsmAtlas();
  bool reloadShaders();
  // (Re)allocates for `layout`; compute: the splat goes through the atomicMin buffer (bindSplatBuffer, resolve),
  // otherwise into the depth attachment of rawFramebuffer(). `label` names the GL objects (ism, micro).
  void allocate(const ism::AtlasLayout& layout, bool compute, const std::string& label);
  bool allocated() const { return mRaw.id() != 0; }
  bool compute() const { return mCompute; }
  const ism::AtlasLayout& layout() const { return mLayout; }

  void bindSplatBuffer() const;  // ML_BINDING_ISM_DEPTH_BITS
  // Compute splats: copies the buffer's nearest depths into the raw texture and resets the buffer to empty.
  void resolve();
  gl::Framebuffer& rawFramebuffer() { return mRawFramebuffer; }
  void pullPush();

  gl::Texture& raw() { return mRaw; }
  // After pull-push (or the raw splat when pull-push is off, or the tile is a single texel).
  gl::Texture& atlas(bool pullPushOn) { return pullPushOn && !mFilled.empty() ? mFilled[0] : mRaw; }

 private:
  gl::Program mResolve, mPull, mPush;
  ism::AtlasLayout mLayout;
  bool mCompute = false;
  gl::Buffer mDepthBits;
  gl::Texture mRaw;  // Depth32F (raster) or R32F (compute, resolved)
  gl::Framebuffer mRawFramebuffer;
  std::vector<gl::Texture> mPulled;  // levels 1..L (RG32F: depth, weight)
  std::vector<gl::Texture> mFilled;  // levels 0..L-1 (RG32F)
  std::vector<gl::Framebuffer> mPulledFramebuffers, mFilledFramebuffers;
};

}  // namespace ml
