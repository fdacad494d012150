#pragma once
// Builds the frame from the pass descriptors (render/RenderGraph.h: the enabled passes, ordered by their inputs),
// allocates the outputs they can size, owns the per-frame state (the View and Lights blocks at fixed bindings),
// runs the passes (a KHR_debug group each, memory barriers derived from their inputs, every binding undone
// after each), collects per-pass GPU times without stalling, and reads results back as EXR layers or a display
// image. No technique code here.
#include <chrono>
#include <map>
#include <memory>
#include <optional>
#include <string>
#include <utility>
#include <vector>

#include "core/Properties.h"
#include "gl/GpuTimer.h"
#include "image/Image.h"
#include "passes/Pass.h"
#include "passes/accumulate/Accumulator.h"
#include "passes/common/TargetFramebuffer.h"
#include "render/RenderGraph.h"
#include "scene/Scene.h"

namespace ml {

class GpuScene;

struct FrameTimings {
  std::vector<std::pair<std::string, double>> passMs;  // GPU time per pass, in execution order
  double gpuTotalMs = 0.0;
  double cpuMs = 0.0;  // wall time of the whole frame on the CPU (with waitForTimings: including the GPU's)
  // The frame the GPU times belong to (they are read back later, not waited for); none: no frame finished yet.
  std::optional<uint64_t> gpuFrame;
};

CameraMatrices cameraMatrices(const Camera& camera, glm::ivec2 size, const Aabb& sceneBounds);

class Renderer {
 public:
  // Throws InputError for scenes the renderer cannot take (e.g. more spot lights than it supports).
  Renderer(const Scene& scene, const Settings& settings);
  ~Renderer();
  Renderer(const Renderer&) = delete;
  Renderer& operator=(const Renderer&) = delete;

  void setSettings(const Settings& settings);
  const Settings& settings() const { return mSettings; }
  glm::ivec2 size() const;

  // Renders a frame. The GPU times returned are those of the newest frame whose timer queries are done (often an
  // earlier one; see FrameTimings::gpuFrame): rendering never waits for them.
  FrameTimings render(const Camera& camera, unsigned frameIndex, double timeSeconds);
  // Waits for the GPU to finish the last frame rendered and returns its times (headless captures and benchmarks,
  // which need this frame's numbers).
  FrameTimings waitForTimings();
  std::vector<std::string> passNames() const;
  const FrameGraph& graph() const { return mGraph; }
  // Recompiles every pass's shaders from disk; false (keeping the old programs) if any fails. The next frame is
  // the same, bit for bit, as before the reload (a GPU test proves it).
  bool reloadShaders();

  // EXR layers by name (see layerNames(), generated from the pass descriptors); a layer whose pass is not in this
  // frame (no lights: no "direct") is written as zeros. InputError for an unknown name.
  static std::vector<std::string> layerNames();
  LayeredImage readLayers(const std::vector<std::string>& names) const;
  DisplayImage readDisplay() const;
  // For the viewer: scales the display image onto the window's default framebuffer.
  void presentToDefaultFramebuffer(glm::ivec2 windowSize);
  const FrameResources& resources() const { return mResources; }
  const CameraMatrices& camera() const { return mCamera; }

 private:
  void buildPasses();
  FrameTimings renderFrame(const Camera& camera, unsigned frameIndex, double timeSeconds);
  // The setting that sizes the GL object `label` (for out-of-memory messages).
  std::string memoryHint(const std::string& label) const;
  // (Re)allocates the outputs whose size the descriptors give (Screen, Fixed, Setting) and puts them in
  // mResources; returns whether anything was reallocated.
  bool allocateOutputs();
  void runPass(size_t index, const FrameContext& context);
  void uploadView(const CameraMatrices& camera, unsigned frameIndex, double timeSeconds, unsigned seed);
  // render.samples > 1: the frame rendered N times with sub-pixel jitter, its layers averaged (Accumulator.h).
  void renderSamples(int samples, unsigned frameIndex, double timeSeconds, unsigned seed);

  const Scene& mScene;
  Settings mSettings;
  std::unique_ptr<GpuScene> mGpuScene;
  FrameGraph mGraph;
  std::vector<std::unique_ptr<Pass>> mPasses;  // parallel to mGraph.passes
  struct Allocation {
    ResourceKind kind = ResourceKind::Texture2D;
    gl::Format format = gl::Format::RGBA32F;
    int width = 0, height = 0, layers = 0;
    std::unique_ptr<gl::Texture> texture;
    std::unique_ptr<gl::Buffer> buffer;
  };
  std::map<std::string, Allocation> mAllocations;
  FrameResources mResources;
  bool mNeedsSetup = true;
  glm::ivec2 mSetupSize{0};
  CameraMatrices mCamera;
  gl::Buffer mViewBlock, mLightsBlock;
  gl::GpuTimer mTimer;
  uint64_t mFramesRendered = 0;
  std::optional<gl::TimedFrame> mLastTimes;
  std::chrono::steady_clock::time_point mLastRenderStart{};
  TargetFramebuffer mDisplayFramebuffer;
  std::unique_ptr<Accumulator> mAccumulator;
};

}  // namespace ml
