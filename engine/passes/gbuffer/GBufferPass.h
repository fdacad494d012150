#pragma once
// gbuffer: rasterises the scene from the camera into world position, normal, albedo, emission and view depth.
// Writes gbuffer.position, gbuffer.normal, gbuffer.albedo, gbuffer.emission, gbuffer.depth.
#include <memory>

#include "gl/Program.h"
#include "passes/Pass.h"

namespace ml {

class GBufferPass final : public Pass {
 public:
  static void registerSettings(PropertyRegistry& registry);
  GBufferPass();
  std::string name() const override { return "gbuffer"; }
  std::vector<std::string> reads() const override { return {}; }
  std::vector<std::string> writes() const override {
    return {"gbuffer.position", "gbuffer.normal", "gbuffer.albedo", "gbuffer.emission", "gbuffer.depth"};
  }
  void setup(const FrameContext& context) override;
  void execute(const FrameContext& context) override;
  bool reloadShaders() override { return mProgram.reload(); }

 private:
  gl::Program mProgram;
  gl::Texture mPosition, mNormal, mAlbedo, mEmission, mViewDepth, mDepth;
  gl::Framebuffer mFramebuffer;
  glm::ivec2 mSize{0};
};

}  // namespace ml
