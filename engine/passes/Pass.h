#pragma once
// The shape every pass has (Falcor's RenderPass, reduced): it is made from its descriptor (PassDescriptor.h:
// name, settings, when it runs, typed inputs and outputs), (re)allocates its private resources in setup(), and
// execute() only binds and dispatches. The renderer owns the frame state (the View and Lights blocks), allocates
// the outputs the descriptor can size, and undoes every binding a pass made before the next one runs.
#include <map>
#include <string>
#include <vector>

#include <glm/glm.hpp>

#include "core/Properties.h"
#include "gl/Resources.h"
#include "passes/PassDescriptor.h"
#include "scene/Scene.h"
#include "scene/ScenePose.h"

namespace ml {

class GpuScene;

struct CameraMatrices {
  glm::mat4 view{1.0f}, projection{1.0f}, viewProjection{1.0f}, inverseViewProjection{1.0f};
  glm::vec3 position{0.0f}, forward{0.0f, 0.0f, -1.0f};
  float nearPlane = 0.01f, farPlane = 100.0f;  // metres
  int width = 1, height = 1;                    // pixels
};

// Named GPU resources of one frame (the blackboard passes exchange data through). The renderer puts the outputs
// it allocates; a pass puts its ByPass outputs in setup().
class FrameResources {
 public:
  void put(const std::string& name, gl::Texture* texture) { mTextures[name] = texture; }
  bool has(const std::string& name) const { return mTextures.count(name) != 0; }
  gl::Texture& get(const std::string& name) const;
  // Storage buffers (e.g. the VPL list) under their own names.
  void putBuffer(const std::string& name, gl::Buffer* buffer) { mBuffers[name] = buffer; }
  bool hasBuffer(const std::string& name) const { return mBuffers.count(name) != 0; }
  gl::Buffer& getBuffer(const std::string& name) const;
  std::vector<std::string> names() const;
  void clear() {
    mTextures.clear();
    mBuffers.clear();
  }

 private:
  std::map<std::string, gl::Texture*> mTextures;
  std::map<std::string, gl::Buffer*> mBuffers;
};

struct FrameContext {
  const Scene& scene;
  const GpuScene& gpuScene;
  const Settings& settings;
  const CameraMatrices& camera;
  FrameResources& resources;
  const PassRegistry& passes;  // the descriptors (tonemap finds the view it shows)
  unsigned frameIndex = 0;
  double timeSeconds = 0.0;
  unsigned seed = 0;
};

class Pass {
 public:
  virtual ~Pass() = default;
  // Called before the first frame and whenever the size or settings change (not every frame). Allocates private
  // resources and publishes ByPass outputs in `resources` (valid until the next setup).
  virtual void setup(const FrameContext& context) = 0;
  virtual void execute(const FrameContext& context) = 0;
  // Called after setup and before the frame's passes when the scene moved (animated lights, objects, media):
  // a pass that caches what depends on them (point sets from the geometry, acceleration structures) updates it.
  virtual void sceneMoved(const FrameContext& context, const SceneChanges& changes) {
    (void)context;
    (void)changes;
  }
  // Rebuilds shader programs from disk; returns false (keeping the old ones) if any fails.
  virtual bool reloadShaders() = 0;
};

}  // namespace ml
