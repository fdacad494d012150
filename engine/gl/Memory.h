#pragma once
// GPU memory accounting: every texture and buffer the engine creates is counted against the device's memory, so that
// a frame that cannot fit (render.size 16384², an 8192² shadow map per light on a small card) stops with one message
// naming the allocation, instead of GL failing the allocation silently (llvmpipe: an incomplete framebuffer later) or
// the system's out-of-memory killer ending the process. The budget is what the device reports when the first
// allocation is made: GL_NVX_gpu_memory_info's available video memory (NVIDIA), GL_ATI_meminfo's free texture
// memory (AMD), and for Mesa's software rasterisers (llvmpipe, softpipe), whose textures live in system memory, the
// system's MemAvailable less 1 GiB for everything else. MANYLIGHTS_GPU_MEMORY_MB overrides it (0: no budget, only
// GL_OUT_OF_MEMORY is checked). Renderer turns OutOfMemory into a message naming the setting to lower.
#include <cstdint>
#include <string>

#include "core/Error.h"

namespace ml::gl {

class OutOfMemory : public RuntimeError {
 public:
  OutOfMemory(std::string label, uint64_t bytes, const std::string& message)
      : RuntimeError(message), mLabel(std::move(label)), mBytes(bytes) {}
  const std::string& label() const { return mLabel; }  // the GL object's label, e.g. "vpl_gather.raw"
  uint64_t bytes() const { return mBytes; }

 private:
  std::string mLabel;
  uint64_t mBytes;
};

struct MemoryBudget {
  uint64_t bytes = 0;  // 0: unknown (no budget: only GL_OUT_OF_MEMORY is checked)
  std::string source;  // where the number came from, for messages
};
// Queried once, with the first allocation (a GL context must be current).
const MemoryBudget& memoryBudget();
uint64_t memoryInUse();  // bytes of live textures and buffers created through engine/gl

// Counts `bytes` for `label` (what is described: "WxH rgba32f"); throws OutOfMemory when the budget would be passed.
void reserveMemory(uint64_t bytes, const std::string& label, const std::string& what);
void releaseMemory(uint64_t bytes);
// After the GL allocation call: GL_OUT_OF_MEMORY releases the reservation and throws OutOfMemory.
void checkAllocation(uint64_t bytes, const std::string& label, const std::string& what);

std::string formatBytes(uint64_t bytes);  // "12.0 MiB", "3.50 GiB"

}  // namespace ml::gl
