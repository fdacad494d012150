#pragma once
// The render targets of reflective shadow maps, shared by rsm (one layer per spot light) and vpl_sample (one
// layer per further-bounce source): three RGBA32F array textures (position, normal, flux) and a depth array, with a
// framebuffer per layer. The layout the VPL sampler reads.
#include <string>
#include <vector>

#include <glm/glm.hpp>

#include "gl/Resources.h"
#include "gl/State.h"

namespace ml {

class RsmTargets {
 public:
  // (Re)allocates for `layers` layers of `resolution`² texels; nothing happens when both are unchanged.
  void resize(int resolution, int layers, const std::string& label) {
    if (resolution == mResolution && layers == mLayers) return;
    mResolution = resolution;
    mLayers = layers;
    auto make = [&](gl::Format f, const std::string& what) {
      return gl::Texture(f, resolution, resolution, layers, gl::Filter::Nearest, label + "." + what);
    };
    mPosition = make(gl::Format::RGBA32F, "position");
    mNormal = make(gl::Format::RGBA32F, "normal");
    mFlux = make(gl::Format::RGBA32F, "flux");
    mDepth = make(gl::Format::Depth32F, "zbuffer");
    mFramebuffers.clear();
    for (int i = 0; i < layers; ++i) {
      gl::Framebuffer fb(label + " layer " + std::to_string(i));
      fb.attach(mPosition, 0, i);
      fb.attach(mNormal, 1, i);
      fb.attach(mFlux, 2, i);
      fb.attachDepth(mDepth, i);
      fb.finish(3, label);
      mFramebuffers.push_back(std::move(fb));
    }
  }
  // Binds layer `layer` for drawing and clears it (colour to zero: no surface; depth to the far plane). Clears obey
  // the write masks, so both are turned on first.
  void bindAndClear(int layer) const {
    const gl::Framebuffer& fb = mFramebuffers[size_t(layer)];
    fb.bind();
    gl::setColorWrite(true);
    gl::setDepth(gl::DepthTest::Less, true);
    for (int a = 0; a < 3; ++a) gl::clearColor(fb, a, glm::vec4(0.0f));
    gl::clearDepth(fb, 1.0f);
  }

  gl::Texture& position() { return mPosition; }
  gl::Texture& normal() { return mNormal; }
  gl::Texture& flux() { return mFlux; }
  const gl::Texture& position() const { return mPosition; }
  const gl::Texture& normal() const { return mNormal; }
  const gl::Texture& flux() const { return mFlux; }
  int resolution() const { return mResolution; }
  int layers() const { return mLayers; }

 private:
  gl::Texture mPosition, mNormal, mFlux, mDepth;
  std::vector<gl::Framebuffer> mFramebuffers;
  int mResolution = 0, mLayers = 0;
};

}  // namespace ml
