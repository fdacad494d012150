// glad first: it blocks the system GL headers that EGL/OSMesa would pull in.
#include <glad/gl.h>
// clang-format off
#include <EGL/egl.h>
#include <EGL/eglext.h>
#include <GL/osmesa.h>
// clang-format on

#include "platform/GlContext.h"

#include <cstring>
#include <vector>

#include "core/Error.h"
#include "core/Log.h"

namespace ml {

namespace {

constexpr int kGlMajor = 4;
constexpr int kGlMinor = 5;
// OSMesa needs a colour buffer to make a context current; we always render into FBOs, so a tiny one does.
constexpr int kOsMesaBufferSize = 16;

bool hasExtension(const char* list, const char* name) {
  if (!list) return false;
  const size_t n = std::strlen(name);
  for (const char* p = list; (p = std::strstr(p, name)) != nullptr; p += n) {
    if ((p == list || p[-1] == ' ') && (p[n] == ' ' || p[n] == '\0')) return true;
  }
  return false;
}

bool loadGl(GLADloadfunc loader, std::string& why) {
  const int version = gladLoadGL(loader);
  if (version == 0) {
    why = "glad could not load OpenGL entry points";
    return false;
  }
  if (GLAD_VERSION_MAJOR(version) * 10 + GLAD_VERSION_MINOR(version) < kGlMajor * 10 + kGlMinor) {
    why = "context is OpenGL " + std::to_string(GLAD_VERSION_MAJOR(version)) + "." +
          std::to_string(GLAD_VERSION_MINOR(version)) + ", need 4.5";
    return false;
  }
  return true;
}

GLADapiproc eglLoader(const char* name) { return reinterpret_cast<GLADapiproc>(eglGetProcAddress(name)); }
GLADapiproc osmesaLoader(const char* name) {
  return reinterpret_cast<GLADapiproc>(OSMesaGetProcAddress(name));
}

class EglContext final : public GlContext {
 public:
  EglContext(EGLDisplay display, EGLContext context, std::string name)
      : mDisplay(display), mContext(context), mName(std::move(name)) {}
  ~EglContext() override {
    eglMakeCurrent(mDisplay, EGL_NO_SURFACE, EGL_NO_SURFACE, EGL_NO_CONTEXT);
    eglDestroyContext(mDisplay, mContext);
    eglTerminate(mDisplay);
  }
  void makeCurrent() override { eglMakeCurrent(mDisplay, EGL_NO_SURFACE, EGL_NO_SURFACE, mContext); }
  std::string platformName() const override { return mName; }

 private:
  EGLDisplay mDisplay;
  EGLContext mContext;
  std::string mName;
};

class OsMesaGlContext final : public GlContext {
 public:
  explicit OsMesaGlContext(OSMesaContext context)
      : mContext(context), mBuffer(size_t(kOsMesaBufferSize) * kOsMesaBufferSize * 4) {}
  ~OsMesaGlContext() override { OSMesaDestroyContext(mContext); }
  void makeCurrent() override {
    OSMesaMakeCurrent(mContext, mBuffer.data(), GL_UNSIGNED_BYTE, kOsMesaBufferSize, kOsMesaBufferSize);
  }
  std::string platformName() const override { return "osmesa"; }

 private:
  OSMesaContext mContext;
  std::vector<unsigned char> mBuffer;
};

// Creates a 4.5 core context on an initialised display and makes it current without a surface.
std::unique_ptr<GlContext> makeEglContext(EGLDisplay display, const std::string& name, bool debug,
                                          std::string& why) {
  EGLint major = 0, minor = 0;
  if (!eglInitialize(display, &major, &minor)) {
    why = "eglInitialize failed";
    return nullptr;
  }
  const char* extensions = eglQueryString(display, EGL_EXTENSIONS);
  if (!hasExtension(extensions, "EGL_KHR_surfaceless_context")) {
    eglTerminate(display);
    why = "no EGL_KHR_surfaceless_context";
    return nullptr;
  }
  if (!eglBindAPI(EGL_OPENGL_API)) {
    eglTerminate(display);
    why = "eglBindAPI(EGL_OPENGL_API) failed";
    return nullptr;
  }
    // EGL_SURFACE_TYPE defaults to EGL_WINDOW_BIT, which surfaceless displays lack; 0 matches every config.
  const EGLint configAttribs[] = {EGL_SURFACE_TYPE, 0, EGL_RENDERABLE_TYPE, EGL_OPENGL_BIT, EGL_NONE};
  EGLConfig config = nullptr;
  EGLint count = 0;
  if (!eglChooseConfig(display, configAttribs, &config, 1, &count) || count < 1) {
    eglTerminate(display);
    why = "no EGL config with EGL_OPENGL_BIT";
    return nullptr;
  }
  const EGLint contextAttribs[] = {EGL_CONTEXT_MAJOR_VERSION,
                                   kGlMajor,
                                   EGL_CONTEXT_MINOR_VERSION,
                                   kGlMinor,
                                   EGL_CONTEXT_OPENGL_PROFILE_MASK,
                                   EGL_CONTEXT_OPENGL_CORE_PROFILE_BIT,
                                   EGL_CONTEXT_OPENGL_DEBUG,
                                   debug ? EGL_TRUE : EGL_FALSE,
                                   EGL_NONE};
  EGLContext context = eglCreateContext(display, config, EGL_NO_CONTEXT, contextAttribs);
  if (context == EGL_NO_CONTEXT) {
    eglTerminate(display);
    why = "eglCreateContext(4.5 core) failed";
    return nullptr;
  }
  if (!eglMakeCurrent(display, EGL_NO_SURFACE, EGL_NO_SURFACE, context)) {
    eglDestroyContext(display, context);
    eglTerminate(display);
    why = "eglMakeCurrent without a surface failed";
    return nullptr;
  }
  auto result = std::make_unique<EglContext>(display, context, name);
  if (!loadGl(eglLoader, why)) return nullptr;
  return result;
}

std::unique_ptr<GlContext> tryEglDevice(bool debug, std::string& why) {
  const char* clientExtensions = eglQueryString(EGL_NO_DISPLAY, EGL_EXTENSIONS);
  if (!hasExtension(clientExtensions, "EGL_EXT_platform_device")) {
    why = "no EGL_EXT_platform_device";
    return nullptr;
  }
  auto queryDevices = reinterpret_cast<PFNEGLQUERYDEVICESEXTPROC>(eglGetProcAddress("eglQueryDevicesEXT"));
  auto queryDeviceString =
      reinterpret_cast<PFNEGLQUERYDEVICESTRINGEXTPROC>(eglGetProcAddress("eglQueryDeviceStringEXT"));
  auto getPlatformDisplay =
      reinterpret_cast<PFNEGLGETPLATFORMDISPLAYEXTPROC>(eglGetProcAddress("eglGetPlatformDisplayEXT"));
  if (!queryDevices || !queryDeviceString || !getPlatformDisplay) {
    why = "EGL device functions missing";
    return nullptr;
  }
  constexpr EGLint kMaxDevices = 16;
  EGLDeviceEXT devices[kMaxDevices];
  EGLint count = 0;
  if (!queryDevices(kMaxDevices, devices, &count) || count == 0) {
    why = "no EGL devices";
    return nullptr;
  }
  why = "no hardware EGL device";
  for (EGLint i = 0; i < count; ++i) {
    // Mesa lists its software rasteriser as a device too; surfaceless covers that case.
    if (hasExtension(queryDeviceString(devices[i], EGL_EXTENSIONS), "EGL_MESA_device_software")) continue;
    EGLDisplay display = getPlatformDisplay(EGL_PLATFORM_DEVICE_EXT, devices[i], nullptr);
    if (display == EGL_NO_DISPLAY) continue;
    if (auto ctx = makeEglContext(display, "egl-device", debug, why)) return ctx;
  }
  return nullptr;
}

std::unique_ptr<GlContext> tryEglSurfaceless(bool debug, std::string& why) {
  const char* clientExtensions = eglQueryString(EGL_NO_DISPLAY, EGL_EXTENSIONS);
  if (!hasExtension(clientExtensions, "EGL_MESA_platform_surfaceless")) {
    why = "no EGL_MESA_platform_surfaceless";
    return nullptr;
  }
  auto getPlatformDisplay =
      reinterpret_cast<PFNEGLGETPLATFORMDISPLAYEXTPROC>(eglGetProcAddress("eglGetPlatformDisplayEXT"));
  if (!getPlatformDisplay) {
    why = "no eglGetPlatformDisplayEXT";
    return nullptr;
  }
  EGLDisplay display = getPlatformDisplay(EGL_PLATFORM_SURFACELESS_MESA, EGL_DEFAULT_DISPLAY, nullptr);
  if (display == EGL_NO_DISPLAY) {
    why = "eglGetPlatformDisplayEXT(surfaceless) failed";
    return nullptr;
  }
  return makeEglContext(display, "egl-surfaceless", debug, why);
}

std::unique_ptr<GlContext> tryOsMesa(bool debug, std::string& why) {
  const int attribs[] = {OSMESA_FORMAT,
                         OSMESA_RGBA,
                         OSMESA_DEPTH_BITS,
                         24,
                         OSMESA_PROFILE,
                         OSMESA_CORE_PROFILE,
                         OSMESA_CONTEXT_MAJOR_VERSION,
                         kGlMajor,
                         OSMESA_CONTEXT_MINOR_VERSION,
                         kGlMinor,
                         0};
  (void)debug;  // OSMesa has no debug-context flag; GL_KHR_debug output still works on Mesa.
  OSMesaContext context = OSMesaCreateContextAttribs(attribs, nullptr);
  if (!context) {
    why = "OSMesaCreateContextAttribs(4.5 core) failed";
    return nullptr;
  }
  auto result = std::make_unique<OsMesaGlContext>(context);
  result->makeCurrent();
  if (!loadGl(osmesaLoader, why)) return nullptr;
  return result;
}

}  // namespace

GlBackend parseGlBackend(const std::string& name) {
  if (name == "auto") return GlBackend::Auto;
  if (name == "egl") return GlBackend::Egl;
  if (name == "osmesa") return GlBackend::OsMesa;
  throw InputError("--gl", "", "unknown GL backend \"" + name + "\" (expected auto, egl or osmesa)");
}

std::string GlContext::renderer() const {
  const auto* s = reinterpret_cast<const char*>(glGetString(GL_RENDERER));
  return s ? s : "";
}
std::string GlContext::version() const {
  const auto* s = reinterpret_cast<const char*>(glGetString(GL_VERSION));
  return s ? s : "";
}

std::unique_ptr<GlContext> createHeadlessContext(const GlContextOptions& options) {
  std::string attempts;
  auto attempt = [&](const char* name, auto&& fn) -> std::unique_ptr<GlContext> {
    std::string why;
    auto ctx = fn(options.debug, why);
    if (!ctx) attempts += std::string(attempts.empty() ? "" : "; ") + name + ": " + why;
    return ctx;
  };
  std::unique_ptr<GlContext> ctx;
  if (options.backend == GlBackend::Auto || options.backend == GlBackend::Egl) {
    ctx = attempt("egl-device", tryEglDevice);
    if (!ctx) ctx = attempt("egl-surfaceless", tryEglSurfaceless);
  }
  if (!ctx && (options.backend == GlBackend::Auto || options.backend == GlBackend::OsMesa)) {
    ctx = attempt("osmesa", tryOsMesa);
  }
  if (!ctx) throw RuntimeError("no OpenGL 4.5 core context could be created (" + attempts + ")");
  logDebug("GL context: ", ctx->platformName(), ", ", ctx->renderer(), ", ", ctx->version());
  return ctx;
}

}  // namespace ml
