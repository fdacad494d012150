// libFuzzer target: the OpenVDB density-grid loader (engine/scene/VdbLoader.cpp): the bytes are a .vdb file whose
// grid "density" is read into the dense grid the renderer uploads (level sets converted, as "convert":
// "sdf_to_fog" asks). With ML_FUZZ_WRITE_SEEDS=DIR it writes its seed files into DIR and exits: small fog volumes,
// a level set, an empty grid, a grid of another name and a vec3 grid (tests/fuzz/run.sh does this).
#include <cmath>
#include <cstdlib>
#include <vector>

#include "FuzzSupport.h"
#include "scene/VdbLoader.h"

namespace {
void writeSeeds(const std::filesystem::path& dir) {
  std::filesystem::create_directories(dir);
  std::vector<float> ramp(4 * 3 * 2);
  for (size_t i = 0; i < ramp.size(); ++i) ramp[i] = float(i) / float(ramp.size());
  ml::writeVdbGrid(dir / "fog_4x3x2.vdb", "density", {4, 3, 2}, ramp, 0.25, {1.0, -2.0, 0.5});
  std::vector<float> one(1, 1.0f);
  ml::writeVdbGrid(dir / "fog_1.vdb", "density", {1, 1, 1}, one, 1e-3, {0.0, 0.0, 0.0});
  std::vector<float> zeros(8, 0.0f);
  ml::writeVdbGrid(dir / "empty.vdb", "density", {2, 2, 2}, zeros, 1.0, {0.0, 0.0, 0.0});
  ml::writeVdbGrid(dir / "other_name.vdb", "temperature", {2, 2, 2}, std::vector<float>(8, 2.0f), 1.0, {0, 0, 0});
  const int n = 6;
  std::vector<float> sdf(size_t(n) * n * n);
  for (int k = 0; k < n; ++k)
    for (int j = 0; j < n; ++j)
      for (int i = 0; i < n; ++i)
        sdf[(size_t(k) * n + j) * n + i] = 0.1f * (std::sqrt(float((i - 2.5) * (i - 2.5) + (j - 2.5) * (j - 2.5) +
                                                                    (k - 2.5) * (k - 2.5))) - 2.0f);
  ml::writeVdbGrid(dir / "level_set.vdb", "density", {n, n, n}, sdf, 0.1, {0.0, 0.0, 0.0}, true);
  ml::writeVdbVectorGrid(dir / "vector.vdb", "density");
}
}  // namespace

extern "C" int LLVMFuzzerInitialize(int*, char***) {
  ml::fuzz::quietLogs();
  if (const char* dir = std::getenv("ML_FUZZ_WRITE_SEEDS")) {
    writeSeeds(dir);
    std::exit(0);
  }
  return 0;
}

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  const auto file = ml::fuzz::writeFile("input.vdb", data, size);
  return ml::fuzz::runOne("fuzz_vdb", [&] {
    ml::VdbSource source{file, "density", true, "fuzz.json", "/media/0"};
    // Well below libFuzzer's -timeout=10: a reader stopped for its time or memory still has to be torn down (an
    // ASan process of a gigabyte and more takes seconds on a loaded machine), and that must fit too.
    source.timeLimitSeconds = 4.0;
    source.memoryLimitBytes = uint64_t(512) << 20;
    (void)ml::loadDensityGrid(source);
  });
}
