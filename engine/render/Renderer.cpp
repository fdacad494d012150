#include "render/Renderer.h"

#include "gl/Memory.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <set>

#include <glm/gtc/matrix_transform.hpp>

#include "core/Error.h"
#include "gl/Debug.h"
#include "gl/State.h"
#include "passes/common/GpuScene.h"
#include "passes/common/SpotLightFrames.h"
#include "render/BuiltinPasses.h"
#include "shared/Bindings.h"
#include "shared/Lights.h"
#include "shared/View.h"

namespace ml {

namespace {
// Depth range of the camera: the near plane is this fraction of the far plane (Depth32F keeps precision).
constexpr float kCameraNearFraction = 1e-4f;
constexpr float kCameraMinNear = 1e-3f;  // m

// GL rows are bottom-up; images here are top-down.
std::vector<float> flipRows(const std::vector<float>& in, int width, int height, int channels) {
  std::vector<float> out(in.size());
  const size_t row = size_t(width) * channels;
  for (int y = 0; y < height; ++y)
    std::copy_n(in.begin() + std::ptrdiff_t(size_t(height - 1 - y) * row), row, out.begin() + std::ptrdiff_t(y * row));
  return out;
}
// Scopes of one name added up, in first-seen order (render.samples runs the passes once per sample).
std::vector<std::pair<std::string, double>> mergeScopes(const std::vector<std::pair<std::string, double>>& in) {
  std::vector<std::pair<std::string, double>> out;
  for (const auto& [name, ms] : in) {
    auto it = std::find_if(out.begin(), out.end(), [&](const auto& p) { return p.first == name; });
    if (it == out.end())
      out.emplace_back(name, ms);
    else
      it->second += ms;
  }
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

Renderer::Renderer(const Scene& scene, const Settings& settings)
    : mPosed(scene.animated() ? std::make_unique<Scene>(scene) : nullptr),
      mScene(mPosed ? *mPosed : scene),
      mSettings(settings) {
  if (scene.lights.size() > ML_MAX_SPOT_LIGHTS)
    throw InputError(scene.file.string(), "/lights",
                     "at most " + std::to_string(ML_MAX_SPOT_LIGHTS) + " spot lights are supported, got " +
                         std::to_string(scene.lights.size()));
  gl::enableDebugOutput();
  mGpuScene = std::make_unique<GpuScene>(scene);
  mViewBlock = gl::Buffer(sizeof(gpu::ViewGpu), nullptr, "renderer View block");
  mLightsBlock = gl::Buffer(sizeof(gpu::SpotLightBlockGpu), nullptr, "renderer Lights block");
  buildPasses();
  gl::throwOnErrors("renderer setup");
}

Renderer::~Renderer() = default;

void Renderer::buildPasses() {
  // Model only what the scene and the settings need: the descriptors' predicates decide, the graph orders.
  FrameGraph graph = buildFrameGraph(builtinPasses(), mScene, mSettings);
  std::map<std::string, std::unique_ptr<Pass>> kept;  // passes still in the frame keep their programs
  for (size_t i = 0; i < mPasses.size(); ++i) kept[mGraph.passes[i].descriptor->name] = std::move(mPasses[i]);
  mPasses.clear();
  for (const GraphPass& p : graph.passes) {
    auto it = kept.find(p.descriptor->name);
    mPasses.push_back(it != kept.end() ? std::move(it->second) : p.descriptor->create());
  }
  mGraph = std::move(graph);
  mNeedsSetup = true;
}

void Renderer::setSettings(const Settings& settings) {
  if (settings.toJson() == mSettings.toJson()) return;  // the same values: nothing to set up again
  mSettings = settings;
  if (buildFrameGraph(builtinPasses(), mScene, mSettings).key() != mGraph.key()) {
    buildPasses();
    gl::throwOnErrors("rebuilding the pass list");
  }
  mNeedsSetup = true;  // setup() runs when the settings change
  mSettingsChanged = true;
}
glm::ivec2 Renderer::size() const { return mSettings.getInt2("render.size"); }

std::vector<std::string> Renderer::passNames() const {
  std::vector<std::string> out;
  for (const GraphPass& p : mGraph.passes) out.push_back(p.descriptor->name);
  return out;
}

const Pass* Renderer::findPass(const std::string& name) const {
  for (size_t i = 0; i < mPasses.size(); ++i)
    if (mGraph.passes[i].descriptor->name == name) return mPasses[i].get();
  return nullptr;
}

bool Renderer::reloadShaders() {
  bool ok = true;
  for (auto& p : mPasses) ok = p->reloadShaders() && ok;
  return ok;
}

bool Renderer::allocateOutputs() {
  const glm::ivec2 screen = size();
  const int spotLayers = std::max(1, int(std::min<size_t>(mScene.lights.size(), ML_MAX_SPOT_LIGHTS)));
  bool changed = false;
  std::set<std::string> wanted;
  for (const GraphPass& p : mGraph.passes) {
    for (const OutputDesc& o : p.descriptor->outputs) {
      if (o.inPlace || o.size.kind == SizeRule::Kind::ByPass) continue;
      wanted.insert(o.name);
      Allocation want;
      want.kind = o.kind;
      want.format = o.format;
      switch (o.size.kind) {
        case SizeRule::Kind::Screen: want.width = screen.x, want.height = screen.y; break;
        case SizeRule::Kind::Fixed: want.width = o.size.width, want.height = o.size.height; break;
        case SizeRule::Kind::Setting:
          want.width = want.height = mSettings.getInt(o.size.setting);
          break;
        case SizeRule::Kind::ByPass: break;
      }
      if (o.kind == ResourceKind::Texture2DArray) want.layers = o.size.layerPerSpotLight ? spotLayers : 1;
      Allocation& have = mAllocations[o.name];
      if (have.kind == want.kind && have.format == want.format && have.width == want.width &&
          have.height == want.height && have.layers == want.layers && (have.texture || have.buffer))
        continue;
      changed = true;
      have = std::move(want);
      if (o.kind == ResourceKind::Buffer)
        have.buffer = std::make_unique<gl::Buffer>(size_t(have.width), nullptr, o.name);
      else if (o.kind == ResourceKind::Texture3D)
        throw RuntimeError("output \"" + o.name + "\": the renderer sizes no 3D textures (declare it ByPass)");
      else
        have.texture = std::make_unique<gl::Texture>(o.format, have.width, have.height, have.layers,
                                                     gl::Filter::Nearest, o.name);
    }
  }
  for (auto it = mAllocations.begin(); it != mAllocations.end();) {
    if (wanted.count(it->first)) {
      ++it;
    } else {
      it = mAllocations.erase(it);
      changed = true;
    }
  }
  return changed;
}

void Renderer::runPass(size_t index, const FrameContext& context) {
  const GraphPass& gp = mGraph.passes[index];
  const std::string& name = gp.descriptor->name;
  // Data written by shader stores (the VPL list) is made visible to how this pass reads it; GL orders render
  // target writes before later texture fetches by itself.
  unsigned barriers = 0;
  for (size_t k = 0; k < gp.inputs.size(); ++k) {
    const OutputDesc* written = gp.producerOutputs[k];
    if (!written || written->writtenBy == Access::Raster) continue;
    const Access read = gp.inputs[k]->readAs;
    barriers |= read == Access::Storage ? gl::kBarrierStorage
                : read == Access::Image ? gl::kBarrierImage
                                        : gl::kBarrierTextureFetch;
  }
  mTimer.begin(name);
  gl::pushDebugGroup(name);
  mLightsBlock.bindUniform(ML_BINDING_SPOT_LIGHTS);
  mViewBlock.bindUniform(ML_BINDING_VIEW);
  gl::memoryBarrier(barriers);
  mPasses[index]->execute(context);
  gl::popDebugGroup();
  mTimer.end();
  gl::resetState();
  gl::resetBindings();
  if (gl::validation()) gl::checkBindingsClear("after pass \"" + name + "\"");
}

std::string Renderer::memoryHint(const std::string& label) const {
  for (const GraphPass& p : mGraph.passes)
    for (const OutputDesc& o : p.descriptor->outputs) {
      if (o.name != label) continue;
      switch (o.size.kind) {
        case SizeRule::Kind::Screen: return "render.size";
        case SizeRule::Kind::Setting:
          return o.size.setting + (o.size.layerPerSpotLight ? " (one layer per spot light)" : "");
        case SizeRule::Kind::Fixed: break;
        case SizeRule::Kind::ByPass: return "the settings of pass " + p.descriptor->name + " (" + o.size.why + ")";
      }
    }
  // Not a declared output: a pass's own texture or buffer, labelled "<pass>.<what>"; or the scene's geometry.
  const std::string prefix = label.substr(0, label.find_first_of(". "));
  for (const GraphPass& p : mGraph.passes)
    if (p.descriptor->name == prefix) {
      std::string list;
      for (const std::string& k : builtinPasses().settingsOf(*p.descriptor)) list += (list.empty() ? "" : ", ") + k;
      return "the settings of pass " + prefix + (list.empty() ? "" : " (" + list + ")");
    }
  return "render.size or the scene's size";
}

FrameTimings Renderer::render(const Camera& camera, unsigned frameIndex, double timeSeconds) {
  try {
    return renderFrame(camera, frameIndex, timeSeconds);
  } catch (const gl::OutOfMemory& e) {
    mNeedsSetup = true;
    throw RuntimeError(std::string(e.what()) + "; the frame does not fit the device's memory: lower " +
                       memoryHint(e.label()));
  }
}

namespace {
bool sameCamera(const CameraMatrices& a, const CameraMatrices& b) {
  return a.view == b.view && a.projection == b.projection && a.width == b.width && a.height == b.height &&
         a.nearPlane == b.nearPlane && a.farPlane == b.farPlane;
}
}  // namespace

std::vector<bool> Renderer::cameraDependentPasses(size_t count) const {
  std::vector<bool> perCamera(count, false);
  std::set<std::string> cameraOutputs;
  for (size_t i = 0; i < count; ++i) {
    const GraphPass& gp = mGraph.passes[i];
    bool dependent = false;
    for (const OutputDesc& o : gp.descriptor->outputs) dependent = dependent || o.size.kind == SizeRule::Kind::Screen;
    for (const InputDesc* in : gp.inputs) dependent = dependent || cameraOutputs.count(in->name) != 0;
    perCamera[i] = dependent;
    if (dependent)
      for (const OutputDesc& o : gp.descriptor->outputs) cameraOutputs.insert(o.name);
  }
  return perCamera;
}

FrameTimings Renderer::renderFrame(const Camera& camera, unsigned frameIndex, double timeSeconds) {
  const auto cpuStart = std::chrono::steady_clock::now();
  // Pose an animated scene at this frame's time; what moved decides what reruns.
  SceneChanges changes;
  if (mPosed) changes = poseScene(*mPosed, timeSeconds);
  if (changes.objects) mGpuScene->updateInstances(mScene);
  mCamera = cameraMatrices(camera, size(), mGpuScene->bounds());
  changes.camera = !mLastFrameCamera || !sameCamera(*mLastFrameCamera, mCamera);
  mLastFrameCamera = mCamera;
  if (size() != mSetupSize) mNeedsSetup = true;
  if (allocateOutputs()) mNeedsSetup = true;
  const unsigned seed = unsigned(mSettings.getInt("render.seed"));
  // vpl_sample.temporal = random: a new VPL pattern every frame (the seed moved by the frame index).
  const bool randomVpls = mSettings.getEnum("vpl_sample.temporal") == "random";
  Settings frameSettings = mSettings;
  if (randomVpls)
    frameSettings.set("vpl_sample.seed",
                      int((int64_t(mSettings.getInt("vpl_sample.seed")) + 7919 * int64_t(frameIndex)) % 2147483647), "",
                      "vpl_sample.temporal");
  const Settings& settings = randomVpls ? frameSettings : mSettings;
  FrameContext context{mScene, *mGpuScene, settings, mCamera, mResources, builtinPasses(), frameIndex, timeSeconds,
                       seed};

  // The frame state every pass sees, uploaded once (per sample with render.samples).
  uploadView(mCamera, frameIndex, timeSeconds, seed);
  const gpu::SpotLightBlockGpu lights = spotLightBlock(mScene.lights, mGpuScene->bounds());
  mLightsBlock.update(0, sizeof(lights), &lights);

  gl::resetState();
  gl::resetBindings();
  const bool fullFrame = mNeedsSetup || mSettingsChanged || changes.sceneMoved() || randomVpls ||
                         !mSettings.getBool("render.incremental");
  // Progressive refinement starts again when what the image shows changed.
  const bool restartAccumulation = mNeedsSetup || mSettingsChanged || changes.any();
  if (mNeedsSetup) {
    mResources.clear();
    for (auto& [name, a] : mAllocations) {
      if (a.texture) mResources.put(name, a.texture.get());
      if (a.buffer) mResources.putBuffer(name, a.buffer.get());
    }
    for (size_t i = 0; i < mPasses.size(); ++i) {
      mPasses[i]->setup(context);
      for (const OutputDesc& o : mGraph.passes[i].descriptor->outputs) {
        const bool published = o.kind == ResourceKind::Buffer ? mResources.hasBuffer(o.name) : mResources.has(o.name);
        if (!published)
          throw RuntimeError("pass \"" + mGraph.passes[i].descriptor->name + "\" declares output \"" + o.name +
                             "\" but did not publish it in setup()");
      }
    }
    gl::resetState();
    gl::resetBindings();
    mNeedsSetup = false;
    mSetupSize = size();
  }
  if (changes.sceneMoved()) {
    for (auto& p : mPasses) p->sceneMoved(context, changes);
    gl::resetState();
    gl::resetBindings();
  }
  mSettingsChanged = false;
  mLastChanges = changes;
  mLastPassesRun.clear();
  mTimer.beginFrame(mFramesRendered);
  const int samples = mSettings.getInt("render.samples");
  if (mProgressive) {
    if (restartAccumulation) mAccumulated = 0;
    renderProgressiveSample(context, frameIndex, timeSeconds, seed);
    mLastPassesRun = passNames();
  } else if (samples > 1) {
    renderSamples(samples, frameIndex, timeSeconds, seed, settings);
    mLastPassesRun = passNames();
  } else {
    const std::vector<bool> perCamera = fullFrame ? std::vector<bool>() : cameraDependentPasses(mPasses.size());
    for (size_t i = 0; i < mPasses.size(); ++i)
      if (fullFrame || perCamera[i]) {
        runPass(i, context);
        mLastPassesRun.push_back(mGraph.passes[i].descriptor->name);
      }
  }
  mTimer.endFrame();
  ++mFramesRendered;
  if (auto t = mTimer.collect(false)) mLastTimes = std::move(t);
  FrameTimings out;
  if (mLastTimes) {
    out.passMs = mergeScopes(mLastTimes->scopes);
    out.gpuFrame = mLastTimes->frame;
    for (const auto& [name, ms] : out.passMs) out.gpuTotalMs += ms;
  }
  mLastRenderStart = cpuStart;
  out.cpuMs = std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - cpuStart).count();
  gl::throwOnErrors("frame " + std::to_string(frameIndex));
  return out;
}

void Renderer::uploadView(const CameraMatrices& camera, unsigned frameIndex, double timeSeconds, unsigned seed) {
  gpu::ViewGpu view;
  view.view = camera.view;
  view.projection = camera.projection;
  view.viewProjection = camera.viewProjection;
  view.inverseViewProjection = camera.inverseViewProjection;
  view.positionNear = glm::vec4(camera.position, camera.nearPlane);
  view.forwardFar = glm::vec4(camera.forward, camera.farPlane);
  view.sizeFrameSeed = glm::ivec4(camera.width, camera.height, int(frameIndex), int(seed));
  view.time = glm::vec4(float(timeSeconds), 0.0f, 0.0f, 0.0f);
  mViewBlock.update(0, sizeof(view), &view);
}

namespace {
// The projection shifted by a sub-pixel offset j (pixels): clip x += 2 jx / W · w (and y).
CameraMatrices jittered(const CameraMatrices& c, glm::vec2 j, glm::ivec2 size) {
  CameraMatrices out = c;
  const glm::mat4 shift =
      glm::translate(glm::mat4(1.0f), glm::vec3(2.0f * j.x / float(size.x), 2.0f * j.y / float(size.y), 0.0f));
  out.projection = shift * c.projection;
  out.viewProjection = out.projection * out.view;
  out.inverseViewProjection = glm::inverse(out.viewProjection);
  return out;
}
}  // namespace

size_t Renderer::layerPassCount() const {
  size_t n = 0;
  for (size_t i = 0; i < mPasses.size(); ++i)
    for (const OutputDesc& o : mGraph.passes[i].descriptor->outputs)
      if (o.layer) n = i + 1;
  return n;
}

std::vector<std::pair<std::string, gl::Texture*>> Renderer::layerTextures() const {
  std::vector<std::pair<std::string, gl::Texture*>> out;
  for (const PassRegistry::Layer& l : builtinPasses().layers())
    if (mResources.has(l.resource)) out.emplace_back(l.resource, &mResources.get(l.resource));
  return out;
}

void Renderer::setProgressive(bool on) {
  if (on == mProgressive) return;
  mProgressive = on;
  mAccumulated = 0;
}

void Renderer::renderProgressiveSample(const FrameContext& base, unsigned frameIndex, double timeSeconds, unsigned seed) {
  if (!mAccumulator) mAccumulator = std::make_unique<Accumulator>();
  const size_t perSample = layerPassCount();
  const std::vector<std::pair<std::string, gl::Texture*>> averaged = layerTextures();
  const int k = mAccumulated;
  const glm::ivec2 sz = size();
  const glm::vec2 j = progressiveJitter(k, seed);
  const CameraMatrices camera = jittered(mCamera, j, sz);
  Settings sampleSettings = base.settings;
  if (k > 0)
    sampleSettings.set("vpl_sample.seed", int((int64_t(base.settings.getInt("vpl_sample.seed")) + k) % int64_t(2147483647)),
                       "", "progressive refinement");
  uploadView(camera, frameIndex, timeSeconds, seed);
  const FrameContext context{mScene, *mGpuScene, sampleSettings, camera, mResources, builtinPasses(), frameIndex,
                             timeSeconds, seed};
  for (size_t i = 0; i < perSample; ++i) runPass(i, context);
  mTimer.begin("progressive");
  for (const auto& [name, texture] : averaged) {
    mAccumulator->add(name, *texture, 1.0f, k == 0);
    mAccumulator->resolve(name, *texture, 1.0f / float(k + 1));
  }
  mTimer.end();
  ++mAccumulated;
  uploadView(mCamera, frameIndex, timeSeconds, seed);
  for (size_t i = perSample; i < mPasses.size(); ++i) runPass(i, base);
}

void Renderer::renderSamples(int samples, unsigned frameIndex, double timeSeconds, unsigned seed,
                             const Settings& settings) {
  if (!mAccumulator) mAccumulator = std::make_unique<Accumulator>();
  // The passes up to the last one that writes an EXR layer run per sample; the rest (display: tonemap, overlay)
  // once, on the averages.
  const size_t perSample = layerPassCount();
  const std::vector<std::pair<std::string, gl::Texture*>> averaged = layerTextures();
  const bool resample = mSettings.getBool("render.resample_vpls");
  const int baseSeed = mSettings.getInt("vpl_sample.seed");
  // Without new VPL sets only what sees the camera changes between samples: passes that write a screen-sized
  // output or read (through any chain) what such a pass wrote. Shadow maps, RSMs, VPLs and their visibility
  // maps are rendered for the first sample only.
  const std::vector<bool> perCamera = cameraDependentPasses(perSample);
  const glm::ivec2 sz = size();
  for (int s = 0; s < samples; ++s) {
    // The projection shifted by the sample's sub-pixel offset: clip x += 2 jx / W · w (and y).
    const glm::vec2 j = sampleJitter(s, samples, seed);
    const CameraMatrices camera = jittered(mCamera, j, sz);
    Settings sampleSettings = settings;
    if (resample)
      sampleSettings.set("vpl_sample.seed", int((int64_t(baseSeed) + s) % int64_t(2147483647)), "",
                         "render.resample_vpls");
    uploadView(camera, frameIndex, timeSeconds, seed);
    const FrameContext context{mScene,  *mGpuScene, sampleSettings, camera,     mResources,
                               builtinPasses(), frameIndex, timeSeconds, seed};
    for (size_t i = 0; i < perSample; ++i)
      if (s == 0 || resample || perCamera[i]) runPass(i, context);
    mTimer.begin("render.samples");
    for (const auto& [name, texture] : averaged) mAccumulator->add(name, *texture, 1.0f / float(samples), s == 0);
    mTimer.end();
  }
  mTimer.begin("render.samples");
  for (const auto& [name, texture] : averaged) mAccumulator->resolve(name, *texture);
  mTimer.end();
  uploadView(mCamera, frameIndex, timeSeconds, seed);
  const FrameContext context{mScene, *mGpuScene, settings, mCamera, mResources, builtinPasses(), frameIndex,
                             timeSeconds, seed};
  for (size_t i = perSample; i < mPasses.size(); ++i) runPass(i, context);
}

FrameTimings Renderer::waitForTimings() {
  if (auto t = mTimer.collect(true)) mLastTimes = std::move(t);
  FrameTimings out;
  if (mLastTimes) {
    out.passMs = mergeScopes(mLastTimes->scopes);
    out.gpuFrame = mLastTimes->frame;
    for (const auto& [name, ms] : out.passMs) out.gpuTotalMs += ms;
  }
  out.cpuMs = std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - mLastRenderStart).count();
  gl::throwOnErrors("reading the GPU timers");
  return out;
}

std::vector<std::string> Renderer::layerNames() { return builtinPasses().layerNames(); }

LayeredImage Renderer::readLayers(const std::vector<std::string>& names) const {
  const glm::ivec2 sz = size();
  const std::vector<PassRegistry::Layer> layers = builtinPasses().layers();
  LayeredImage image;
  image.width = sz.x;
  image.height = sz.y;
  for (const std::string& name : names) {
    auto it = std::find_if(layers.begin(), layers.end(), [&](const PassRegistry::Layer& l) { return name == l.info.name; });
    if (it == layers.end()) {
      std::string list;
      for (const auto& l : layers) list += (list.empty() ? "" : ", ") + l.info.name;
      throw InputError("", "", "unknown output layer \"" + name + "\" (expected one of: " + list + ")");
    }
    ImageLayer layer;
    layer.name = name;
    layer.channels = it->info.channels;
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

void Renderer::presentToDefaultFramebuffer(glm::ivec2 windowSize) {
  const gl::Texture& display = mResources.get("tonemap.display");
  const gl::Framebuffer& fb = mDisplayFramebuffer.get({&display}, nullptr, "renderer display");
  gl::bindDefaultFramebuffer();
  gl::setViewport(0, 0, windowSize.x, windowSize.y);
  gl::blitToDefaultFramebuffer(fb, display.width(), display.height(), windowSize.x, windowSize.y);
  gl::throwOnErrors("presenting the frame");
}

}  // namespace ml
