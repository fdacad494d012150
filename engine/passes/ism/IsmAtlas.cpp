#include "passes/ism/IsmAtlas.h"

#include "core/Error.h"
#include "gl/State.h"
#include "shared/Bindings.h"
#include "shared/Ism.h"

namespace ml {

void checkTileSize(int tile, const std::string& tileKey) {
  if (!ism::isPowerOfTwo(tile))
    throw InputError("", tileKey, "must be a power of two (16, 32, 64 or 128), got " + std::to_string(tile));
}

ism::AtlasLayout checkedAtlasLayout(int vpls, int tile, const std::string& tileKey) {
  const auto layout = ism::atlasLayout(vpls, tile, gl::maxTextureSize());
  if (!layout)
    throw InputError("", tileKey,
                     std::to_string(vpls) + " VPL maps of " + std::to_string(tile) + "² texels do not fit in a " +
                         std::to_string(gl::maxTextureSize()) + "² atlas; lower " + tileKey + " or vpl_sample.count");
  return *layout;
}

IsmAtlas::IsmAtlas()
    : mResolve({{gl::Stage::Vertex, "common/fullscreen.vert"}, {gl::Stage::Fragment, "passes/ism/resolve.frag"}}, "",
               "ism resolve"),
      mPull({{gl::Stage::Vertex, "common/fullscreen.vert"}, {gl::Stage::Fragment, "passes/ism/pull.frag"}}, "",
            "ism pull"),
      mPush({{gl::Stage::Vertex, "common/fullscreen.vert"}, {gl::Stage::Fragment, "passes/ism/push.frag"}}, "",
            "ism push") {}

bool IsmAtlas::reloadShaders() {
  bool ok = mResolve.reload();
  ok = mPull.reload() && ok;
  return mPush.reload() && ok;
}

void IsmAtlas::allocate(const ism::AtlasLayout& layout, bool compute, const std::string& label) {
  mLayout = layout;
  mCompute = compute;
  const int w = mLayout.width(), h = mLayout.height();
  mRawFramebuffer = gl::Framebuffer(label + " raw");
  if (compute) {
    mRaw = gl::Texture(gl::Format::R32F, w, h, 0, gl::Filter::Nearest, label + ".atlas_raw");
    mRawFramebuffer.attach(mRaw, 0);
    mRawFramebuffer.finish(1, label + " raw");
    const std::vector<float> empty(size_t(w) * h, float(ML_ISM_EMPTY_DEPTH));
    mDepthBits = gl::Buffer(empty.size() * sizeof(float), empty.data(), label + " depth bits");
  } else {
    mRaw = gl::Texture(gl::Format::Depth32F, w, h, 0, gl::Filter::Nearest, label + ".atlas_raw");
    mRawFramebuffer.attachDepth(mRaw);
    mRawFramebuffer.finish(0, label + " raw");
    mDepthBits = gl::Buffer();
  }
  mPulled.clear();
  mFilled.clear();
  mPulledFramebuffers.clear();
  mFilledFramebuffers.clear();
  const int levels = ism::pyramidLevels(mLayout.tile);
  for (int l = 0; l < levels; ++l) {
    const std::string n = std::to_string(l);
    if (l > 0) {
      mPulled.emplace_back(gl::Format::RG32F, w >> l, h >> l, 0, gl::Filter::Nearest, label + " pulled " + n);
      gl::Framebuffer fb(label + " pulled " + n);
      fb.attach(mPulled.back(), 0);
      fb.finish(1, label + " pull");
      mPulledFramebuffers.push_back(std::move(fb));
    }
    if (l < levels - 1) {
      mFilled.emplace_back(gl::Format::RG32F, w >> l, h >> l, 0, gl::Filter::Nearest, label + " filled " + n);
      gl::Framebuffer fb(label + " filled " + n);
      fb.attach(mFilled.back(), 0);
      fb.finish(1, label + " push");
      mFilledFramebuffers.push_back(std::move(fb));
    }
  }
}

void IsmAtlas::bindSplatBuffer() const { mDepthBits.bindStorage(ML_BINDING_ISM_DEPTH_BITS); }

void IsmAtlas::resolve() {
  gl::memoryBarrierAll();
  mDepthBits.bindStorage(ML_BINDING_ISM_DEPTH_BITS);
  mRawFramebuffer.bind();
  gl::setViewport(0, 0, mLayout.width(), mLayout.height());
  mResolve.use();
  mResolve.set("uAtlasWidth", mLayout.width());
  gl::drawFullscreenTriangle();
  gl::memoryBarrierAll();  // the reset buffer, before the next frame's atomics
}

void IsmAtlas::pullPush() {
  const int levels = int(mPulled.size()) + 1;
  mPull.use();
  for (int l = 1; l < levels; ++l) {
    const gl::Texture& fine = l == 1 ? mRaw : mPulled[size_t(l - 2)];
    fine.bind(ML_UNIT_SOURCE);
    mPull.set("uFineIsDepth", l == 1 ? 1 : 0);
    mPulledFramebuffers[size_t(l - 1)].bind();
    gl::setViewport(0, 0, mLayout.width() >> l, mLayout.height() >> l);
    gl::drawFullscreenTriangle();
  }
  mPush.use();
  for (int l = levels - 2; l >= 0; --l) {
    const gl::Texture& pulled = l == 0 ? mRaw : mPulled[size_t(l - 1)];
    const gl::Texture& coarse = l == levels - 2 ? mPulled.back() : mFilled[size_t(l + 1)];
    pulled.bind(ML_UNIT_SOURCE);
    coarse.bind(ML_UNIT_SOURCE_2);
    mPush.set("uPulledIsDepth", l == 0 ? 1 : 0);
    mPush.set("uTile", mLayout.tile >> l);
    mFilledFramebuffers[size_t(l)].bind();
    gl::setViewport(0, 0, mLayout.width() >> l, mLayout.height() >> l);
    gl::drawFullscreenTriangle();
  }
}

}  // namespace ml
