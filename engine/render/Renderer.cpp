#include "render/Renderer.h"

#include <algorithm>
#include <chrono>
#include <cmath>

#include <glm/gtc/matrix_transform.hpp>

#include "core/Error.h"
#include "gl/Debug.h"
#include "gl/State.h"
#include "passes/common/GpuScene.h"
#include "passes/composite/CompositePass.h"
#include "passes/direct/DirectPass.h"
#include "passes/gbuffer/GBufferPass.h"
#include "passes/ism/IsmPass.h"
#include "passes/light_shadow/LightShadowPass.h"
#include "passes/rsm/RsmPass.h"
#include "passes/shadow_exact/ShadowExactPass.h"
#include "passes/ssbc/SsbcPass.h"
#include "passes/tonemap/TonemapPass.h"
#include "passes/vpl_gather/VplGatherPass.h"
#include "passes/vpl_overlay/VplOverlayPass.h"
#include "passes/vpl_sample/VplSamplePass.h"
#include "shared/Lights.h"

namespace ml {

namespace {
// Depth range of the camera: the near plane is this fraction of the far plane (Depth32F keeps precision).
constexpr float kCameraNearFraction = 1e-4f;
constexpr float kCameraMinNear = 1e-3f;  // m

struct LayerSource {
  const char* layer;
  const char* resource;
  std::vector<std::string> channels;
};
const std::vector<LayerSource>& layerSources() {
  static const std::vector<LayerSource> sources = {
      {"combined", "composite.combined", {"R", "G", "B", "A"}},
      {"direct", "direct.radiance", {"R", "G", "B", "A"}},
      {"indirect", "vpl_gather.indirect", {"R", "G", "B", "A"}},
      {"residual", "vpl_gather.residual", {"R", "G", "B", "A"}},
      {"compensation", "ssbc.compensation", {"R", "G", "B", "A"}},
      {"compensation_1", "ssbc.iteration_1", {"R", "G", "B", "A"}},
      {"compensation_2", "ssbc.iteration_2", {"R", "G", "B", "A"}},
      {"ssbc_samples", "ssbc.samples", {"R", "G", "B", "A"}},
      {"emission", "gbuffer.emission", {"R", "G", "B", "A"}},
      {"albedo", "gbuffer.albedo", {"R", "G", "B", "A"}},
      {"normal", "gbuffer.normal", {"X", "Y", "Z"}},
      {"depth", "gbuffer.depth", {"Z"}},
  };
  return sources;
}

// GL rows are bottom-up; images here are top-down.
std::vector<float> flipRows(const std::vector<float>& in, int width, int height, int channels) {
  std::vector<float> out(in.size());
  const size_t row = size_t(width) * channels;
  for (int y = 0; y < height; ++y)
    std::copy_n(in.begin() + std::ptrdiff_t(size_t(height - 1 - y) * row), row, out.begin() + std::ptrdiff_t(y * row));
  return out;
}
}  // namespace

CameraMatrices cameraMatrices(const Camera& camera, glm::ivec2 size, const Aabb& bounds) {
  CameraMatrices m;
  m.width = size.x;
  m.height = size.y;
  m.position = camera.position;
  m.forward = glm::normalize(camera.target - camera.position);
  float farPlane = 10.0f;
  if (!bounds.empty()) farPlane = (glm::length(bounds.center() - camera.position) + bounds.radius()) * 1.01f;
  m.farPlane = std::max(farPlane, 1e-2f);
  m.nearPlane = std::max(kCameraMinNear, m.farPlane * kCameraNearFraction);
  m.view = glm::lookAt(camera.position, camera.target, camera.up);
  m.projection = glm::perspective(glm::radians(camera.fovYDeg), float(size.x) / float(size.y), m.nearPlane,
                                  m.farPlane);
  m.viewProjection = m.projection * m.view;
  m.inverseViewProjection = glm::inverse(m.viewProjection);
  return m;
}

Renderer::Renderer(const Scene& scene, const Settings& settings) : mScene(scene), mSettings(settings) {
  if (scene.lights.size() > ML_MAX_SPOT_LIGHTS)
    throw InputError(scene.file.string(), "/lights",
                     "at most " + std::to_string(ML_MAX_SPOT_LIGHTS) + " spot lights are supported, got " +
                         std::to_string(scene.lights.size()));
  gl::enableDebugOutput();
  mGpuScene = std::make_unique<GpuScene>(scene);
  buildPasses();
  gl::throwOnErrors("renderer setup");
}

Renderer::~Renderer() = default;

std::string Renderer::passListKey() const {
  const bool lights = !mScene.lights.empty();
  const bool indirect = lights && mSettings.getBool("vpl_gather.enabled");
  return std::string(lights ? "L" : "-") + (indirect ? "I" + mSettings.getEnum("vpl_gather.visibility") : "-") +
         (indirect && SsbcPass::needed(mSettings) ? "S" : "-");
}

void Renderer::buildPasses() {
  // Model only what the scene and the settings need: no lights, no shadow maps, direct or indirect light; no
  // indirect light, no RSM, VPLs or VPL shadow maps; no visibility, no shadow maps for the VPLs.
  mPasses.clear();
  mPassListKey = passListKey();
  const bool lights = !mScene.lights.empty();
  const bool indirect = lights && mSettings.getBool("vpl_gather.enabled");
  mPasses.push_back(std::make_unique<GBufferPass>());
  if (lights) {
    mPasses.push_back(std::make_unique<LightShadowPass>());
    mPasses.push_back(std::make_unique<DirectPass>());
  }
  if (indirect) {
    mPasses.push_back(std::make_unique<RsmPass>());
    mPasses.push_back(std::make_unique<VplSamplePass>());
    if (mSettings.getEnum("vpl_gather.visibility") == "exact") mPasses.push_back(std::make_unique<ShadowExactPass>());
    if (mSettings.getEnum("vpl_gather.visibility") == "ism") mPasses.push_back(std::make_unique<IsmPass>());
    mPasses.push_back(std::make_unique<VplGatherPass>());
    if (SsbcPass::needed(mSettings)) mPasses.push_back(std::make_unique<SsbcPass>());
  }
  mPasses.push_back(std::make_unique<CompositePass>());
  mPasses.push_back(std::make_unique<TonemapPass>());
  if (indirect) mPasses.push_back(std::make_unique<VplOverlayPass>());  // draws over tonemap.display
}

void Renderer::setSettings(const Settings& settings) {
  mSettings = settings;
  if (passListKey() != mPassListKey) {
    mResources.clear();
    buildPasses();
    gl::throwOnErrors("rebuilding the pass list");
  }
}
glm::ivec2 Renderer::size() const { return mSettings.getInt2("render.size"); }

std::vector<std::string> Renderer::passNames() const {
  std::vector<std::string> out;
  for (const auto& p : mPasses) out.push_back(p->name());
  return out;
}

bool Renderer::reloadShaders() {
  bool ok = true;
  for (auto& p : mPasses) ok = p->reloadShaders() && ok;
  return ok;
}

FrameTimings Renderer::render(const Camera& camera, unsigned frameIndex, double timeSeconds) {
  const auto cpuStart = std::chrono::steady_clock::now();
  mCamera = cameraMatrices(camera, size(), mGpuScene->bounds());
  FrameContext context{mScene, *mGpuScene, mSettings, mCamera, mResources, frameIndex, timeSeconds,
                       unsigned(mSettings.getInt("render.seed"))};
  mResources.clear();
  for (auto& p : mPasses) p->setup(context);
  mTimer.beginFrame();
  for (auto& p : mPasses) {
    gl::resetState();
    mTimer.begin(p->name());
    p->execute(context);
    mTimer.end();
  }
  gl::resetState();
  FrameTimings t;
  t.passMs = mTimer.endFrame();
  for (const auto& [name, ms] : t.passMs) t.gpuTotalMs += ms;
  t.cpuMs = std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - cpuStart).count();
  gl::throwOnErrors("frame " + std::to_string(frameIndex));
  return t;
}

const std::vector<std::string>& Renderer::layerNames() {
  static const std::vector<std::string> names = [] {
    std::vector<std::string> n;
    for (const auto& s : layerSources()) n.push_back(s.layer);
    return n;
  }();
  return names;
}

LayeredImage Renderer::readLayers(const std::vector<std::string>& names) const {
  const glm::ivec2 sz = size();
  LayeredImage image;
  image.width = sz.x;
  image.height = sz.y;
  for (const std::string& name : names) {
    auto it = std::find_if(layerSources().begin(), layerSources().end(),
                           [&](const LayerSource& s) { return name == s.layer; });
    if (it == layerSources().end()) {
      std::string list;
      for (const auto& n : layerNames()) list += (list.empty() ? "" : ", ") + n;
      throw InputError("", "", "unknown output layer \"" + name + "\" (expected one of: " + list + ")");
    }
    ImageLayer layer;
    layer.name = name;
    layer.channels = it->channels;
    layer.width = sz.x;
    layer.height = sz.y;
    const size_t channels = layer.channels.size();
    layer.data.assign(size_t(sz.x) * sz.y * channels, 0.0f);
    if (mResources.has(it->resource)) {
      const gl::Texture& tex = mResources.get(it->resource);
      const int texChannels = gl::channelCount(tex.format());
      const std::vector<float> raw = flipRows(tex.readFloats(), sz.x, sz.y, texChannels);
      for (size_t i = 0; i < size_t(sz.x) * sz.y; ++i)
        for (size_t c = 0; c < channels && c < size_t(texChannels); ++c)
          layer.data[i * channels + c] = raw[i * size_t(texChannels) + c];
    }
    image.add(std::move(layer));
  }
  gl::throwOnErrors("reading output layers");
  return image;
}

DisplayImage Renderer::readDisplay() const {
  const glm::ivec2 sz = size();
  const gl::Texture& tex = mResources.get("tonemap.display");
  const std::vector<float> raw = flipRows(tex.readFloats(), sz.x, sz.y, 4);
  DisplayImage out;
  out.width = sz.x;
  out.height = sz.y;
  out.rgba8.resize(raw.size());
  for (size_t i = 0; i < raw.size(); ++i)
    out.rgba8[i] = uint8_t(std::lround(std::clamp(raw[i], 0.0f, 1.0f) * 255.0f));
  gl::throwOnErrors("reading the display image");
  return out;
}

const gl::Framebuffer& Renderer::displayFramebuffer() const {
  for (const auto& p : mPasses)
    if (auto* t = dynamic_cast<const TonemapPass*>(p.get())) return t->framebuffer();
  throw RuntimeError("no tonemap pass");
}

void Renderer::presentToDefaultFramebuffer(glm::ivec2 windowSize) const {
  const glm::ivec2 sz = size();
  gl::bindDefaultFramebuffer();
  gl::setViewport(0, 0, windowSize.x, windowSize.y);
  gl::blitToDefaultFramebuffer(displayFramebuffer(), sz.x, sz.y, windowSize.x, windowSize.y);
  gl::throwOnErrors("presenting the frame");
}

}  // namespace ml
