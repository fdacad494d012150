#include "gl/Memory.h"

#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <fstream>
#include <sstream>

#include "core/Log.h"
#include "gl/Gl.h"

namespace ml::gl {

namespace {
constexpr GLenum kNvxAvailableKb = 0x9049;  // GL_GPU_MEMORY_INFO_CURRENT_AVAILABLE_VIDMEM_NVX
constexpr GLenum kAtiTextureFreeKb = 0x87FC;  // GL_TEXTURE_FREE_MEMORY_ATI: 4 ints, [0] = free KB
constexpr uint64_t kSystemReserve = uint64_t(1) << 30;

uint64_t gInUse = 0;

bool hasExtension(const char* name) {
  GLint n = 0;
  glGetIntegerv(GL_NUM_EXTENSIONS, &n);
  for (GLint i = 0; i < n; ++i) {
    const auto* e = reinterpret_cast<const char*>(glGetStringi(GL_EXTENSIONS, GLuint(i)));
    if (e && std::strcmp(e, name) == 0) return true;
  }
  return false;
}

uint64_t memAvailable() {
  std::ifstream in("/proc/meminfo");
  std::string key;
  uint64_t kb = 0;
  std::string unit;
  while (in >> key >> kb >> unit)
    if (key == "MemAvailable:") return kb * 1024;
  return 0;
}

MemoryBudget queryBudget() {
  MemoryBudget b;
  if (const char* env = std::getenv("MANYLIGHTS_GPU_MEMORY_MB")) {
    b.bytes = uint64_t(std::strtoull(env, nullptr, 10)) << 20;
    b.source = "MANYLIGHTS_GPU_MEMORY_MB";
    return b;
  }
  const auto* rendererText = reinterpret_cast<const char*>(glGetString(GL_RENDERER));
  const std::string renderer = rendererText ? rendererText : "";
  if (hasExtension("GL_NVX_gpu_memory_info")) {
    GLint kb = 0;
    glGetIntegerv(kNvxAvailableKb, &kb);
    b.bytes = uint64_t(kb) * 1024;
    b.source = "available video memory (GL_NVX_gpu_memory_info)";
  } else if (hasExtension("GL_ATI_meminfo")) {
    GLint kb[4] = {0, 0, 0, 0};
    glGetIntegerv(kAtiTextureFreeKb, kb);
    b.bytes = uint64_t(kb[0]) * 1024;
    b.source = "free texture memory (GL_ATI_meminfo)";
  } else if (renderer.find("llvmpipe") != std::string::npos || renderer.find("softpipe") != std::string::npos) {
    const uint64_t avail = memAvailable();
    b.bytes = avail > 2 * kSystemReserve ? avail - kSystemReserve : avail / 2;
    b.source = "system memory available to " + renderer.substr(0, renderer.find(' ')) + ", less 1 GiB";
  }
  while (glGetError() != GL_NO_ERROR) {
  }
  if (b.bytes) logDebug("GPU memory budget: ", formatBytes(b.bytes), " (", b.source, ")");
  return b;
}

std::string describe(uint64_t bytes, const std::string& label, const std::string& what) {
  return label + " (" + what + ", " + formatBytes(bytes) + ")";
}
}  // namespace

std::string formatBytes(uint64_t bytes) {
  char text[32];
  const double mib = double(bytes) / double(1 << 20);
  if (mib >= 1024.0) std::snprintf(text, sizeof text, "%.2f GiB", mib / 1024.0);
  else std::snprintf(text, sizeof text, "%.1f MiB", mib);
  return text;
}

const MemoryBudget& memoryBudget() {
  static const MemoryBudget budget = queryBudget();
  return budget;
}

uint64_t memoryInUse() { return gInUse; }

void reserveMemory(uint64_t bytes, const std::string& label, const std::string& what) {
  const MemoryBudget& b = memoryBudget();
  if (b.bytes && gInUse + bytes > b.bytes)
    throw OutOfMemory(label, bytes,
                      "out of GPU memory: " + describe(bytes, label, what) + " would bring the frame's textures and "
                      "buffers to " + formatBytes(gInUse + bytes) + ", more than the " + formatBytes(b.bytes) + " of " +
                      b.source);
  gInUse += bytes;
}

void releaseMemory(uint64_t bytes) { gInUse = bytes > gInUse ? 0 : gInUse - bytes; }

void checkAllocation(uint64_t bytes, const std::string& label, const std::string& what) {
  GLenum e = glGetError();
  bool oom = false;
  for (; e != GL_NO_ERROR; e = glGetError()) oom = oom || e == GL_OUT_OF_MEMORY;
  if (oom) {
    releaseMemory(bytes);
    throw OutOfMemory(label, bytes, "out of GPU memory: the driver could not allocate " + describe(bytes, label, what));
  }
}

}  // namespace ml::gl
