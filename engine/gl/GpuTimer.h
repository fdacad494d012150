#pragma once
// Per-pass GPU times from GL timestamp queries (glQueryCounter, so scopes may nest). Results are read at the end
// of a frame; on llvmpipe they measure the CPU rasteriser, so compare ratios within one run only.
#include <string>
#include <utility>
#include <vector>

namespace ml::gl {

class GpuTimer {
 public:
  GpuTimer() = default;
  ~GpuTimer();
  GpuTimer(const GpuTimer&) = delete;
  GpuTimer& operator=(const GpuTimer&) = delete;

  void beginFrame();
  void begin(const std::string& name);
  void end();
  // Waits for the queries of this frame; returns (name, milliseconds) in begin order.
  std::vector<std::pair<std::string, double>> endFrame();

 private:
  unsigned query();
  std::vector<unsigned> mPool;
  size_t mUsed = 0;
  struct Scope {
    std::string name;
    unsigned begin = 0, end = 0;
  };
  std::vector<Scope> mScopes;
  std::vector<size_t> mOpen;
};

}  // namespace ml::gl
