#pragma once
// OpenVDB grids as dense density grids (the only file that includes OpenVDB is VdbLoader.cpp: it takes ~30 s to
// compile). Bad input is an InputError naming the scene file and the JSON path of the medium's field.
#include <cstdint>
#include <filesystem>
#include <string>
#include <vector>

#include <glm/glm.hpp>

#include "scene/Scene.h"

namespace ml {

struct VdbSource {
  std::filesystem::path file;  // the .vdb
  std::string gridName;        // e.g. "density"
  bool convertSdfToFog = false;  // a level set is refused unless this asks for OpenVDB's sdfToFogVolume
  // For messages: the scene file and the JSON path of the medium ("/media/0").
  std::string sceneFile, jsonPath;
  // The file is read by OpenVDB in a child process (see loadDensityGrid); one that takes longer is refused.
  double timeLimitSeconds = 120.0;
  // ... and one whose memory grows past this (0: 1.5 GiB + 16 bytes per byte of the file) is stopped and refused.
  uint64_t memoryLimitBytes = 0;
};

// Checks the file's structure (scene/VdbHeader.h), then reads the grid with OpenVDB in a child process (fork), so
// that a damaged file which makes OpenVDB crash, read out of bounds or hang is refused with an InputError instead.
// Reads the grid's active voxels into a dense grid with one voxel of zero padding (DensityGrid in Scene.h); the
// grid's index-to-world transform is its own (linear maps only). Errors: missing file, not a VDB file, no grid of
// that name (the message lists the grids the file has), not a scalar float grid, a level set without
// convertSdfToFog.
DensityGrid loadDensityGrid(const VdbSource& source);

// Writes a float grid (fog volume, or a level set when levelSet) of size.x × size.y × size.z voxels (x fastest,
// voxel (i, j, k) at index (i, j, k)) with a uniform voxel size (m) and a translation: for tests and tools.
void writeVdbGrid(const std::filesystem::path& file, const std::string& gridName, glm::ivec3 size,
                  const std::vector<float>& values, double voxelSize, glm::dvec3 translation, bool levelSet = false);

// A grid of vec3 values (not a density): for tests of the loader's refusal.
void writeVdbVectorGrid(const std::filesystem::path& file, const std::string& gridName);

// Mitsuba 3's binary grid volume (.vol: "VOL", version 3, float32, x fastest, one channel, bounding box), the
// dense grid as given, and the world transform of its unit cube (texel centres at (i + 0.5) / size, as the
// renderer's 3D texture): what scripts/reference.py reads for a `gridvolume`.
void writeMitsubaVol(const std::filesystem::path& file, const DensityGrid& grid);
glm::mat4 unitCubeToWorld(const DensityGrid& grid);

}  // namespace ml
