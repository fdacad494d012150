#include "core/Error.h"
#include "passes/Pass.h"

namespace ml {

gl::Texture& FrameResources::get(const std::string& name) const {
  auto it = mTextures.find(name);
  if (it == mTextures.end()) throw RuntimeError("frame resource \"" + name + "\" was not written by any pass");
  return *it->second;
}

gl::Buffer& FrameResources::getBuffer(const std::string& name) const {
  auto it = mBuffers.find(name);
  if (it == mBuffers.end()) throw RuntimeError("frame buffer \"" + name + "\" was not written by any pass");
  return *it->second;
}

std::vector<std::string> FrameResources::names() const {
  std::vector<std::string> out;
  for (const auto& [k, v] : mTextures) out.push_back(k);
  for (const auto& [k, v] : mBuffers) out.push_back(k);
  return out;
}

}  // namespace ml
