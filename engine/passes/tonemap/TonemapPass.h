#pragma once
// tonemap: HDR radiance -> display image through OpenColorIO (GPU shader generated from the in-code config).
// Reads the buffer named by tonemap.source (default the combined radiance); writes tonemap.display (RGBA8,
// display-encoded), which PNG output and the viewer use.
#include <memory>

#include "gl/Program.h"
#include "passes/Pass.h"
#include "passes/common/ScreenTarget.h"

namespace ml {

class DisplayTransform;

class TonemapPass final : public Pass {
 public:
  static void registerSettings(PropertyRegistry& registry);
  // tonemap.source value -> frame resource.
  static std::string sourceResource(const std::string& source);

  TonemapPass();
  ~TonemapPass() override;
  std::string name() const override { return "tonemap"; }
  std::vector<std::string> reads() const override { return {"composite.combined"}; }
  std::vector<std::string> writes() const override { return {"tonemap.display"}; }
  void setup(const FrameContext& context) override;
  void execute(const FrameContext& context) override;
  bool reloadShaders() override;
  const gl::Framebuffer& framebuffer() const { return mTarget.framebuffer(); }

 private:
  void buildProgram(const std::string& view);
  std::string mView;
  std::unique_ptr<DisplayTransform> mTransform;
  struct Lut {
    gl::Texture texture;
    std::string sampler;
  };
  std::vector<Lut> mLuts;
  gl::Program mProgram;
  ScreenTarget mTarget;
};

}  // namespace ml
