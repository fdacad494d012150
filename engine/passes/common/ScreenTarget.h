#pragma once
// One colour texture at the camera's resolution with its framebuffer: the output of a full-screen pass.
// Reallocated only when the size changes.
#include <string>

#include <glm/glm.hpp>

#include "gl/Resources.h"

namespace ml {

class ScreenTarget {
 public:
  void resize(glm::ivec2 size, gl::Format format, const std::string& label) {
    if (size == mSize) return;
    mSize = size;
    mTexture = gl::Texture(format, size.x, size.y, 0, gl::Filter::Nearest, label);
    mFramebuffer = gl::Framebuffer(label);
    mFramebuffer.attach(mTexture, 0);
    mFramebuffer.finish(1, label);
  }
  gl::Texture& texture() { return mTexture; }
  const gl::Framebuffer& framebuffer() const { return mFramebuffer; }
  glm::ivec2 size() const { return mSize; }

 private:
  gl::Texture mTexture;
  gl::Framebuffer mFramebuffer;
  glm::ivec2 mSize{0};
};

}  // namespace ml
