#pragma once
// A bounds check of an OpenVDB file's structure before OpenVDB reads it. OpenVDB trusts the lengths and counts it
// reads (a metadata string declares 2 GiB, a map declares 4 billion entries) and allocates or loops accordingly;
// on a damaged or hostile file that is gigabytes of memory or minutes of work for a few kilobytes of input. This
// reads the header, the file's metadata, the grid descriptors and, for each grid, its compression flags, metadata,
// transform type name and root-node counts, and checks every declared length and count against the bytes left in
// the file. It does not decode values: what passes here is then read by OpenVDB as usual.
#include <cstdint>
#include <filesystem>
#include <string>

namespace ml {

// The oldest file format read (OpenVDB 3.0, 2014: per-grid compression); older files are refused.
inline constexpr uint32_t kVdbOldestFileVersion = 222;

// Returns an empty string when the structure is within bounds, else what is wrong (one line, no file name).
std::string checkVdbStructure(const std::filesystem::path& file);

}  // namespace ml
