#include "scene/VdbHeader.h"

#include <cstring>
#include <fstream>
#include <stdexcept>
#include <vector>

namespace ml {

namespace {
constexpr int64_t kVdbMagic = 0x56444220;  // "VDB " as OpenVDB writes it: a little-endian int64
constexpr uint32_t kGridInstancingVersion = 216;

struct Malformed : std::runtime_error {
  using std::runtime_error::runtime_error;
};

class Cursor {
 public:
  explicit Cursor(const std::filesystem::path& file) : mIn(file, std::ios::binary) {
    if (!mIn) throw Malformed("cannot be opened");
    mIn.seekg(0, std::ios::end);
    mSize = uint64_t(mIn.tellg());
    mIn.seekg(0);
  }
  uint64_t size() const { return mSize; }
  uint64_t left() const { return mSize - mPos; }
  void seek(int64_t pos, const char* what) {
    if (pos < 0 || uint64_t(pos) > mSize)
      throw Malformed(std::string(what) + " points at byte " + std::to_string(pos) + ", past the end of the " +
                      std::to_string(mSize) + "-byte file");
    mPos = uint64_t(pos);
    mIn.seekg(pos);
  }
  void need(uint64_t n, const std::string& what) const {
    if (n > left())
      throw Malformed(what + " needs " + std::to_string(n) + " bytes at byte " + std::to_string(mPos) + ", but only " +
                      std::to_string(left()) + " are left");
  }
  template <class T>
  T read(const char* what) {
    need(sizeof(T), what);
    T v{};
    mIn.read(reinterpret_cast<char*>(&v), sizeof(T));
    mPos += sizeof(T);
    return v;
  }
  void skip(uint64_t n, const std::string& what) {
    need(n, what);
    mPos += n;
    mIn.seekg(int64_t(mPos));
  }
  std::string string(const char* what) {
    const uint32_t n = read<uint32_t>(what);
    need(n, std::string(what) + " (a string of " + std::to_string(n) + " bytes)");
    if (n > 4096) {  // long strings (e.g. metadata text) are only skipped
      skip(n, what);
      return {};
    }
    std::string s(n, '\0');
    mIn.read(s.data(), n);
    mPos += n;
    return s;
  }

 private:
  std::ifstream mIn;
  uint64_t mSize = 0, mPos = 0;
};

void metaMap(Cursor& c, const char* owner) {
  const uint32_t count = c.read<uint32_t>("the metadata count");
  // Each entry holds at least a name length, a type length and a value size.
  c.need(uint64_t(count) * 12, std::string(owner) + "'s " + std::to_string(count) + " metadata entries");
  for (uint32_t i = 0; i < count; ++i) {
    c.string("a metadata name");
    c.string("a metadata type");
    const uint32_t bytes = c.read<uint32_t>("a metadata value size");
    c.skip(bytes, "a metadata value of " + std::to_string(bytes) + " bytes");
  }
}

void check(Cursor& c) {
  if (c.size() < 8 || c.read<int64_t>("the magic number") != kVdbMagic) throw Malformed("does not start with the VDB magic number");
  const uint32_t version = c.read<uint32_t>("the file format version");
  if (version < kVdbOldestFileVersion)
    throw Malformed("has file format version " + std::to_string(version) + "; versions from " +
                    std::to_string(kVdbOldestFileVersion) + " (OpenVDB 3.0) on are read");
  c.read<uint32_t>("the library major version");
  c.read<uint32_t>("the library minor version");
  const bool hasGridOffsets = c.read<char>("the grid offsets flag") != 0;
  c.skip(36, "the file's UUID");
  metaMap(c, "the file");
  if (!hasGridOffsets) return;  // grids stored back to back: OpenVDB reads them in order, nothing to seek
  const int32_t grids = c.read<int32_t>("the grid count");
  if (grids < 0) throw Malformed("declares " + std::to_string(grids) + " grids");
  // A descriptor holds at least three lengths (name, type, instance parent) and three offsets.
  c.need(uint64_t(grids) * (12 + 24), std::to_string(grids) + " grid descriptors");
  for (int32_t g = 0; g < grids; ++g) {
    c.string("a grid name");
    c.string("a grid type");
    if (version >= kGridInstancingVersion) c.string("a grid's instance parent");
    const int64_t gridPos = c.read<int64_t>("a grid position");
    const int64_t blockPos = c.read<int64_t>("a grid's data position");
    const int64_t endPos = c.read<int64_t>("a grid's end position");
    if (!(gridPos <= blockPos && blockPos <= endPos))
      throw Malformed("grid " + std::to_string(g) + " has its positions out of order");
    c.seek(endPos, "a grid's end position");
    c.seek(blockPos, "a grid's data position");
    c.seek(gridPos, "a grid position");
    c.read<uint32_t>("a grid's compression flags");
    metaMap(c, "a grid");
    c.string("a grid's transform type");
    c.seek(endPos, "a grid's end position");
  }
}
}  // namespace

std::string checkVdbStructure(const std::filesystem::path& file) {
  try {
    Cursor c(file);
    check(c);
  } catch (const Malformed& e) {
    return e.what();
  }
  return {};
}

}  // namespace ml
