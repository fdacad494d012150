#pragma once
// The shape every pass has (Falcor's RenderPass, reduced): a name, the named resources it reads and writes,
// settings it owns (registered in a PropertyRegistry under "<name>."), resources it (re)allocates in setup(),
// and execute(), which only binds and dispatches.
#include <map>
#include <string>
#include <vector>

#include <glm/glm.hpp>

#include "core/Properties.h"
#include "gl/Resources.h"
#include "scene/Scene.h"

namespace ml {

class GpuScene;

struct CameraMatrices {
  glm::mat4 view{1.0f}, projection{1.0f}, viewProjection{1.0f}, inverseViewProjection{1.0f};
  glm::vec3 position{0.0f}, forward{0.0f, 0.0f, -1.0f};
  float nearPlane = 0.01f, farPlane = 100.0f;  // metres
  int width = 1, height = 1;                    // pixels
};

// Named GPU resources of one frame (the blackboard passes exchange data through).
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
  unsigned frameIndex = 0;
  double timeSeconds = 0.0;
  unsigned seed = 0;
};

class Pass {
 public:
  virtual ~Pass() = default;
  virtual std::string name() const = 0;
  virtual std::vector<std::string> reads() const = 0;
  virtual std::vector<std::string> writes() const = 0;
  // Called before the first frame and whenever the size, scene or settings change. Allocates resources and
  // publishes the written ones in `resources` (they stay valid until the next setup).
  virtual void setup(const FrameContext& context) = 0;
  virtual void execute(const FrameContext& context) = 0;
  // Rebuilds shader programs from disk; returns false (keeping the old ones) if any fails.
  virtual bool reloadShaders() = 0;
};

}  // namespace ml
