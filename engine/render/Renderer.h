#pragma once
// Builds the pass list from the scene and the settings ("model only what the scene needs"), runs frames,
// collects per-pass GPU times and reads results back as EXR layers or a display image. No technique code here.
#include <memory>
#include <string>
#include <utility>
#include <vector>

#include "core/Properties.h"
#include "gl/GpuTimer.h"
#include "image/Image.h"
#include "passes/Pass.h"
#include "scene/Scene.h"

namespace ml {

class GpuScene;

struct FrameTimings {
  std::vector<std::pair<std::string, double>> passMs;  // GPU time per pass, in execution order
  double gpuTotalMs = 0.0;
  double cpuMs = 0.0;  // wall time of the whole frame on the CPU, including waiting for the GPU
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

  FrameTimings render(const Camera& camera, unsigned frameIndex, double timeSeconds);
  std::vector<std::string> passNames() const;
  bool reloadShaders();

  // EXR layers by name (see layerNames()); a layer whose pass is not in this frame (no lights: no "direct") is
  // written as zeros. InputError for an unknown name.
  static const std::vector<std::string>& layerNames();
  LayeredImage readLayers(const std::vector<std::string>& names) const;
  DisplayImage readDisplay() const;
  // For the viewer: the framebuffer holding the display image (tonemap output), and its size.
  const gl::Framebuffer& displayFramebuffer() const;
  // For the viewer: scales the display image onto the window's default framebuffer.
  void presentToDefaultFramebuffer(glm::ivec2 windowSize) const;
  const FrameResources& resources() const { return mResources; }
  const CameraMatrices& camera() const { return mCamera; }

 private:
  void buildPasses();
  // What decides the pass list (lights present, indirect on, VPL visibility); the list is rebuilt when it changes.
  std::string passListKey() const;

  const Scene& mScene;
  std::string mPassListKey;
  Settings mSettings;
  std::unique_ptr<GpuScene> mGpuScene;
  std::vector<std::unique_ptr<Pass>> mPasses;
  FrameResources mResources;
  CameraMatrices mCamera;
  gl::GpuTimer mTimer;
};

}  // namespace ml
