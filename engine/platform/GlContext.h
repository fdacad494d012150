#pragma once
// OpenGL 4.5 core contexts. Headless is just another platform: EGL on the device platform (NVIDIA, headless),
// EGL surfaceless (Mesa), OSMesa; and GLFW windows for the viewer. Nothing outside engine/platform/ and app/ sees
// windows. Creating a context also loads the GL entry points (glad) for it.
#include <memory>
#include <string>

namespace ml {

enum class GlBackend { Auto, Egl, OsMesa };

// "auto" | "egl" | "osmesa"; InputError for anything else.
GlBackend parseGlBackend(const std::string& name);

struct GlContextOptions {
  GlBackend backend = GlBackend::Auto;
  bool debug = true;  // a debug context: GL_KHR_debug messages are reported (and errors counted)
};

class GlContext {
 public:
  virtual ~GlContext() = default;
  virtual void makeCurrent() = 0;
  // "egl-device", "egl-surfaceless", "osmesa", "glfw".
  virtual std::string platformName() const = 0;
  // GL_RENDERER, GL_VERSION of the current context.
  std::string renderer() const;
  std::string version() const;
};

// Tries, for Auto: EGL device platform (hardware devices only), EGL surfaceless, then OSMesa; logs what it picked.
// Throws RuntimeError naming every attempt if none gives a 4.5 core context.
std::unique_ptr<GlContext> createHeadlessContext(const GlContextOptions& options = {});

}  // namespace ml
