#include "scene/VdbLoader.h"

#include <algorithm>
#include <cstdio>
#include <fstream>

#include <openvdb/openvdb.h>
#include <openvdb/tools/LevelSetUtil.h>

#include "core/Error.h"
#include "core/Log.h"
#include "scene/VdbHeader.h"

namespace ml {

namespace {
// One zero voxel around the active box: trilinear lookups fade to the background (0) at the box's faces.
constexpr int kPadding = 1;

void initializeOnce() {
  static const bool done = [] {
    openvdb::initialize();
    return true;
  }();
  (void)done;
}

glm::mat4 toGlm(const openvdb::math::Mat4d& m) {
  // OpenVDB multiplies row vectors (world = index · M); glm column vectors: G[i][j] = M(i, j).
  glm::mat4 g(1.0f);
  for (int i = 0; i < 4; ++i)
    for (int j = 0; j < 4; ++j) g[i][j] = float(m(i, j));
  return g;
}
}  // namespace

glm::mat4 DensityGrid::worldToUvw() const {
  // index -> texture coordinates: (index - origin + 0.5) / size.
  const glm::vec3 n(size);
  glm::mat4 indexToUvw(1.0f);
  for (int a = 0; a < 3; ++a) {
    indexToUvw[a][a] = 1.0f / n[a];
    indexToUvw[3][a] = (0.5f - float(indexOrigin[a])) / n[a];
  }
  return indexToUvw * glm::inverse(indexToWorld);
}

glm::mat4 unitCubeToWorld(const DensityGrid& grid) { return glm::inverse(grid.worldToUvw()); }

DensityGrid loadDensityGrid(const VdbSource& s) {
  initializeOnce();
  auto fail = [&](const std::string& field, const std::string& message) -> void {
    throw InputError(s.sceneFile, s.jsonPath + field, message);
  };
  if (!std::filesystem::exists(s.file)) fail("/vdb", "no such file " + s.file.string());
  if (const std::string bad = checkVdbStructure(s.file); !bad.empty())
    fail("/vdb", s.file.string() + " is not an OpenVDB file manylights can read (" + bad + ")");
  openvdb::io::File file(s.file.string());
  try {
    file.open(false);
  } catch (const openvdb::Exception& e) {
    fail("/vdb", s.file.string() + " is not an OpenVDB file (" + e.what() + ")");
  }
  std::vector<std::string> names;
  for (auto it = file.beginName(); it != file.endName(); ++it) names.push_back(it.gridName());
  if (std::find(names.begin(), names.end(), s.gridName) == names.end()) {
    std::string list;
    for (const auto& n : names) list += (list.empty() ? "" : ", ") + ("\"" + n + "\"");
    file.close();
    fail("/grid", "no grid \"" + s.gridName + "\" in " + s.file.string() + " (it has " +
                      (list.empty() ? std::string("no grids") : list) + ")");
  }
  openvdb::GridBase::Ptr base;
  try {
    base = file.readGrid(s.gridName);
  } catch (const openvdb::Exception& e) {
    file.close();
    fail("/vdb", "cannot read grid \"" + s.gridName + "\" of " + s.file.string() + ": " + e.what());
  }
  file.close();
  openvdb::FloatGrid::Ptr grid = openvdb::gridPtrCast<openvdb::FloatGrid>(base);
  if (!grid)
    fail("/grid", "grid \"" + s.gridName + "\" of " + s.file.string() + " holds " + base->valueType() +
                      " values, not scalar floats (a density grid)");
  if (grid->getGridClass() == openvdb::GRID_LEVEL_SET) {
    if (!s.convertSdfToFog)
      fail("/grid", "grid \"" + s.gridName + "\" of " + s.file.string() +
                        " is a level set (signed distances), not a density; add \"convert\": \"sdf_to_fog\" to use "
                        "OpenVDB's conversion to a fog volume");
    openvdb::tools::sdfToFogVolume(*grid);
  }
  const openvdb::math::Transform& transform = grid->transform();
  if (!transform.isLinear())
    fail("/vdb", "grid \"" + s.gridName + "\" of " + s.file.string() + " has a non-linear (frustum) transform");

  DensityGrid out;
  openvdb::CoordBBox box = grid->evalActiveVoxelBoundingBox();
  if (box.empty()) box = openvdb::CoordBBox(openvdb::Coord(0), openvdb::Coord(0));  // an empty grid: one zero voxel
  const openvdb::Coord lo = box.min(), hi = box.max();
  out.indexOrigin = glm::ivec3(lo.x(), lo.y(), lo.z()) - kPadding;
  out.size = glm::ivec3(hi.x() - lo.x() + 1, hi.y() - lo.y() + 1, hi.z() - lo.z() + 1) + 2 * kPadding;
  out.values.assign(size_t(out.size.x) * out.size.y * out.size.z, 0.0f);
  auto accessor = grid->getConstAccessor();
  for (int k = kPadding; k < out.size.z - kPadding; ++k)
    for (int j = kPadding; j < out.size.y - kPadding; ++j)
      for (int i = kPadding; i < out.size.x - kPadding; ++i) {
        const openvdb::Coord c(out.indexOrigin.x + i, out.indexOrigin.y + j, out.indexOrigin.z + k);
        const float v = accessor.getValue(c);
        out.values[(size_t(k) * out.size.y + j) * out.size.x + i] = v;
        out.maxValue = std::max(out.maxValue, v);
      }
  out.activeVoxels = size_t(grid->activeVoxelCount());
  out.indexToWorld = toGlm(transform.baseMap()->getAffineMap()->getMat4());
  for (float v : out.values)
    if (!(v >= 0.0f) || !std::isfinite(v))
      fail("/grid", "grid \"" + s.gridName + "\" of " + s.file.string() +
                        " has negative or non-finite values (a density must be >= 0)");
  return out;
}

void writeVdbGrid(const std::filesystem::path& file, const std::string& gridName, glm::ivec3 size,
                  const std::vector<float>& values, double voxelSize, glm::dvec3 translation, bool levelSet) {
  initializeOnce();
  openvdb::FloatGrid::Ptr grid = openvdb::FloatGrid::create(levelSet ? 0.15f : 0.0f);
  grid->setName(gridName);
  grid->setGridClass(levelSet ? openvdb::GRID_LEVEL_SET : openvdb::GRID_FOG_VOLUME);
  openvdb::math::Transform::Ptr t = openvdb::math::Transform::createLinearTransform(voxelSize);
  t->postTranslate(openvdb::Vec3d(translation.x, translation.y, translation.z));
  grid->setTransform(t);
  auto accessor = grid->getAccessor();
  for (int k = 0; k < size.z; ++k)
    for (int j = 0; j < size.y; ++j)
      for (int i = 0; i < size.x; ++i) {
        const float v = values[(size_t(k) * size.y + j) * size.x + i];
        accessor.setValue(openvdb::Coord(i, j, k), v);  // every voxel active, zeros included (a box of known values)
      }
  openvdb::io::File f(file.string());
  f.write({grid});
  f.close();
}

void writeVdbVectorGrid(const std::filesystem::path& file, const std::string& gridName) {
  initializeOnce();
  openvdb::Vec3SGrid::Ptr grid = openvdb::Vec3SGrid::create(openvdb::Vec3s(0.0f));
  grid->setName(gridName);
  grid->getAccessor().setValue(openvdb::Coord(0, 0, 0), openvdb::Vec3s(1.0f, 2.0f, 3.0f));
  openvdb::io::File f(file.string());
  f.write({grid});
  f.close();
}

void writeMitsubaVol(const std::filesystem::path& file, const DensityGrid& grid) {
  std::ofstream out(file, std::ios::binary);
  if (!out) throw RuntimeError("cannot write " + file.string());
  auto put = [&](const void* p, size_t n) { out.write(static_cast<const char*>(p), std::streamsize(n)); };
  put("VOL", 3);
  const uint8_t version = 3;
  put(&version, 1);
  const int32_t encoding = 1, channels = 1;  // float32, one channel
  const int32_t dims[3] = {grid.size.x, grid.size.y, grid.size.z};
  put(&encoding, 4);
  put(dims, 12);
  put(&channels, 4);
  // The bounding box is informative; Mitsuba places the grid with to_world (unitCubeToWorld).
  const glm::mat4 m = unitCubeToWorld(grid);
  const glm::vec3 a = glm::vec3(m * glm::vec4(0, 0, 0, 1)), b = glm::vec3(m * glm::vec4(1, 1, 1, 1));
  const float bbox[6] = {std::min(a.x, b.x), std::min(a.y, b.y), std::min(a.z, b.z),
                         std::max(a.x, b.x), std::max(a.y, b.y), std::max(a.z, b.z)};
  put(bbox, 24);
  put(grid.values.data(), grid.values.size() * sizeof(float));
  if (!out) throw RuntimeError("cannot write " + file.string());
}

}  // namespace ml
