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
#include "scene/ScenePose.h"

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
  // earlier one; see FrameTimings::gpuFrame): rendering never waits for them. An animated scene is posed at
  // timeSeconds (its camera is the caller's: cameraAt(scene, t), then any overrides). With render.incremental,
  // a frame whose lights, objects, media and settings did not change reruns only the passes that see the camera.
  FrameTimings render(const Camera& camera, unsigned frameIndex, double timeSeconds);
  // Progressive refinement (the viewer while nothing moves; `render --accumulate N`): each frame is one more sample
  // (progressiveJitter's sub-pixel offset and vpl_sample.seed + its index, so a new VPL set) averaged into every
  // EXR layer; a frame whose camera, scene or settings changed starts again from one sample. Sample 0 is an
  // ordinary frame. render.samples is not applied on top.
  void setProgressive(bool on);
  bool progressive() const { return mProgressive; }
  int accumulatedSamples() const { return mAccumulated; }
  // What the last frame changed against the one before it, and the passes it ran (render.incremental).
  const SceneChanges& lastChanges() const { return mLastChanges; }
  const std::vector<std::string>& lastPassesRun() const { return mLastPassesRun; }
  // The scene as the last frame posed it (the scene given, when it is not animated).
  const Scene& scene() const { return mScene; }
  // Waits for the GPU to finish the last frame rendered and returns its times (headless captures and benchmarks,
  // which need this frame's numbers).
  FrameTimings waitForTimings();
  std::vector<std::string> passNames() const;
  const FrameGraph& graph() const { return mGraph; }
  // The frame's pass of that name, or null (tests and diagnostics look inside a pass).
  const Pass* findPass(const std::string& name) const;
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
  // Per pass, up to `count`: whether it sees the camera (writes a screen-sized output, or reads through any chain
  // what such a pass wrote). Only these change when only the camera moves.
  std::vector<bool> cameraDependentPasses(size_t count) const;
  // The passes up to the last one that writes an EXR layer (render.samples and progressive refinement run them per
  // sample; the display passes once), and the layers' textures in this frame.
  size_t layerPassCount() const;
  std::vector<std::pair<std::string, gl::Texture*>> layerTextures() const;
  void uploadView(const CameraMatrices& camera, unsigned frameIndex, double timeSeconds, unsigned seed);
  // render.samples > 1: the frame rendered N times with sub-pixel jitter, its layers averaged (Accumulator.h).
  void renderSamples(int samples, unsigned frameIndex, double timeSeconds, unsigned seed, const Settings& settings);

  std::unique_ptr<Scene> mPosed;  // an animated scene's copy, posed at each frame's time
  const Scene& mScene;            // *mPosed, or the scene given
  Settings mSettings;
  SceneChanges mLastChanges;
  std::vector<std::string> mLastPassesRun;
  std::optional<CameraMatrices> mLastFrameCamera;  // the camera of the last frame (render.incremental)
  bool mSettingsChanged = true;
  bool mProgressive = false;
  int mAccumulated = 0;
  void renderProgressiveSample(const FrameContext& context, unsigned frameIndex, double timeSeconds, unsigned seed);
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
