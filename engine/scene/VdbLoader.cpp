#include "scene/VdbLoader.h"

#include <algorithm>
#include <cstdio>
#include <fstream>

#include <fcntl.h>
#include <poll.h>
#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cerrno>
#include <chrono>
#include <cstring>

#include <openvdb/openvdb.h>
#include <openvdb/tools/LevelSetUtil.h>
#include <tbb/task_arena.h>

#include "core/Error.h"
#include "core/Log.h"
#include "scene/VdbHeader.h"

namespace ml {

namespace {
// One zero voxel around the active box: trilinear lookups fade to the background (0) at the box's faces.
constexpr int kPadding = 1;
// The largest dense grid read (2^28 floats, 1 GiB); media.max_resolution then box-filters it for the GPU.
constexpr size_t kMaxDenseVoxels = size_t(1) << 28;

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

namespace {
// Reads the grid with OpenVDB in this process (the child of readInChild).
DensityGrid readDensityGrid(const VdbSource& s) {
  initializeOnce();
  auto fail = [&](const std::string& field, const std::string& message) -> void {
    throw InputError(s.sceneFile, s.jsonPath + field, message);
  };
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
  const double voxels = (double(hi.x()) - lo.x() + 1 + 2 * kPadding) * (double(hi.y()) - lo.y() + 1 + 2 * kPadding) *
                        (double(hi.z()) - lo.z() + 1 + 2 * kPadding);
  if (voxels > double(kMaxDenseVoxels))
    fail("/vdb", "grid \"" + s.gridName + "\" of " + s.file.string() + ": its active voxels span " +
                     std::to_string(hi.x() - lo.x() + 1) + " x " + std::to_string(hi.y() - lo.y() + 1) + " x " +
                     std::to_string(hi.z() - lo.z() + 1) + " voxels, more than the " +
                     std::to_string(kMaxDenseVoxels) + " (1 GiB of floats) read as a dense grid; crop or resample it");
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

// The child's answer on the pipe: a tag, then either the grid or the refusal.
enum class Reply : char { Grid = 'G', Refused = 'E', Failed = 'R' };

bool writeAll(int fd, const void* data, size_t n) {
  const char* p = static_cast<const char*>(data);
  while (n > 0) {
    const ssize_t w = ::write(fd, p, n);
    if (w < 0 && errno == EINTR) continue;
    if (w <= 0) return false;
    p += w;
    n -= size_t(w);
  }
  return true;
}

void writeString(int fd, const std::string& text) {
  const uint64_t n = text.size();
  writeAll(fd, &n, sizeof n);
  writeAll(fd, text.data(), text.size());
}

class ReplyReader {
 public:
  explicit ReplyReader(std::string bytes) : mBytes(std::move(bytes)) {}
  bool read(void* out, size_t n) {
    if (mBytes.size() - mPos < n) return false;
    std::memcpy(out, mBytes.data() + mPos, n);
    mPos += n;
    return true;
  }
  bool string(std::string& out) {
    uint64_t n = 0;
    if (!read(&n, sizeof n) || mBytes.size() - mPos < n) return false;
    out.assign(mBytes, mPos, size_t(n));
    mPos += size_t(n);
    return true;
  }

 private:
  std::string mBytes;
  size_t mPos = 0;
};

// Resident memory of a process (0 when it cannot be read).
uint64_t residentBytes(pid_t pid) {
  std::ifstream in("/proc/" + std::to_string(pid) + "/statm");
  uint64_t pages = 0, resident = 0;
  if (!(in >> pages >> resident)) return 0;
  return resident * uint64_t(::sysconf(_SC_PAGESIZE));
}

extern "C" void __sanitizer_set_death_callback(void (*)(void)) __attribute__((weak));

// OpenVDB trusts the files it reads: a damaged one can make it read past a buffer (fuzz_vdb found a heap overflow
// in its Blosc block reader, io::bloscFromStream) or loop for minutes. So the grid is read in a child process
// (fork): the child sends the dense grid (or the refusal) back through a pipe and exits; if it dies, or takes longer
// than the time limit, the file is refused with one message. The child runs OpenVDB's parallel parts in a one-thread
// TBB arena (no worker threads are inherited through fork) and leaves with _exit (no destructors of the parent's
// state run twice).
// retryOnTimeout: a child forked while another thread of the parent held a lock (the GL driver's, the sanitizer's)
// can wait on it for ever — seen once in CI's sanitizer run, on a test's 2 KB grid that reads in milliseconds. A
// child that times out is killed and the file read once more in a new one before it is refused.
DensityGrid readInChild(const VdbSource& s, bool retryOnTimeout = true) {
  auto refuse = [&](const std::string& why) -> void {
    throw InputError(s.sceneFile, s.jsonPath + "/vdb",
                     s.file.string() + " is not an OpenVDB file manylights can read (" + why + ")");
  };
  // OpenVDB's type registries are filled here, once, so that each child starts with them (registering starts no
  // threads; the child's TBB work runs in its own one-thread arena).
  initializeOnce();
  int fds[2];
  if (::pipe(fds) != 0) throw RuntimeError(std::string("pipe: ") + std::strerror(errno));
  std::fflush(nullptr);
  const pid_t pid = ::fork();
  if (pid < 0) {
    ::close(fds[0]);
    ::close(fds[1]);
    throw RuntimeError(std::string("fork: ") + std::strerror(errno));
  }
  if (pid == 0) {
    ::close(fds[0]);
    // A sanitizer report in the child is the parent's refusal, not a crash of a fuzzing run.
    if (__sanitizer_set_death_callback) __sanitizer_set_death_callback(nullptr);
    // What a dying child prints (glibc's "malloc(): corrupted top size", a sanitizer report) is not the user's
    // message: the parent's one refusal is. ML_VDB_READER_STDERR=1 keeps it, for debugging.
    if (!std::getenv("ML_VDB_READER_STDERR")) {
      const int devNull = ::open("/dev/null", O_WRONLY);
      if (devNull >= 0) ::dup2(devNull, 2);
    }
    Reply tag = Reply::Failed;
    std::string message, field;
    DensityGrid g;
    try {
      tbb::task_arena arena(1);
      arena.execute([&] { g = readDensityGrid(s); });
      tag = Reply::Grid;
    } catch (const InputError& e) {
      tag = Reply::Refused;
      field = e.jsonPath().substr(std::min(e.jsonPath().size(), s.jsonPath.size()));
      message = e.message();
    } catch (const std::exception& e) {
      message = e.what();
    } catch (...) {
      message = "unknown exception";
    }
    writeAll(fds[1], &tag, 1);
    if (tag == Reply::Grid) {
      writeAll(fds[1], &g.size, sizeof g.size);
      writeAll(fds[1], &g.indexOrigin, sizeof g.indexOrigin);
      writeAll(fds[1], &g.indexToWorld, sizeof g.indexToWorld);
      writeAll(fds[1], &g.maxValue, sizeof g.maxValue);
      const uint64_t active = g.activeVoxels;
      writeAll(fds[1], &active, sizeof active);
      writeAll(fds[1], g.values.data(), g.values.size() * sizeof(float));
    } else {
      writeString(fds[1], field);
      writeString(fds[1], message);
    }
    ::close(fds[1]);
    ::_exit(0);
  }
  ::close(fds[1]);
  std::string bytes;
  const auto deadline = std::chrono::steady_clock::now() + std::chrono::duration<double>(s.timeLimitSeconds);
  // A damaged file can also make OpenVDB allocate without end (a root node declaring billions of children: 20 GB
  // for a 10 KB file, found by fuzz_vdb). The child's resident memory is watched while it reads: more than the
  // largest dense grid read (1 GiB), room for OpenVDB's tree and 16 bytes per byte of the file, above what it
  // started with (the parent's pages it shares), and it is stopped.
  const uint64_t memoryLimit = s.memoryLimitBytes
                                   ? s.memoryLimitBytes
                                   : (uint64_t(3) << 29) + 16 * uint64_t(std::filesystem::file_size(s.file));
  const uint64_t memoryStart = residentBytes(pid);
  bool timedOut = false, tooLarge = false;
  uint64_t memoryPeak = 0;
  char buffer[1 << 16];
  for (;;) {
    const auto left = std::chrono::duration_cast<std::chrono::milliseconds>(deadline - std::chrono::steady_clock::now());
    if (left.count() <= 0) {
      timedOut = true;
      break;
    }
    const uint64_t resident = residentBytes(pid);
    memoryPeak = std::max(memoryPeak, resident > memoryStart ? resident - memoryStart : 0);
    if (memoryPeak > memoryLimit) {
      tooLarge = true;
      break;
    }
    pollfd p{fds[0], POLLIN, 0};
    const int r = ::poll(&p, 1, int(std::min<long long>(left.count(), 20)));
    if (r < 0 && errno == EINTR) continue;
    if (r == 0) continue;
    const ssize_t n = ::read(fds[0], buffer, sizeof buffer);
    if (n < 0 && errno == EINTR) continue;
    if (n <= 0) break;
    bytes.append(buffer, size_t(n));
  }
  ::close(fds[0]);
  if (timedOut || tooLarge) ::kill(pid, SIGKILL);
  int status = 0;
  while (::waitpid(pid, &status, 0) < 0 && errno == EINTR) {
  }
  if (timedOut && retryOnTimeout) return readInChild(s, false);
  if (timedOut) refuse("reading it took longer than " + std::to_string(int(s.timeLimitSeconds)) + " s");
  if (tooLarge)
    refuse("reading it needed more than " + std::to_string(memoryLimit >> 20) + " MiB of memory for a " +
           std::to_string(std::filesystem::file_size(s.file)) + "-byte file");
  if (WIFSIGNALED(status)) refuse(std::string("OpenVDB crashed reading it: ") + strsignal(WTERMSIG(status)));
  if (!WIFEXITED(status) || WEXITSTATUS(status) != 0)
    refuse("OpenVDB failed reading it (the reader exited with status " + std::to_string(WEXITSTATUS(status)) + ")");
  ReplyReader in(std::move(bytes));
  Reply tag{};
  if (!in.read(&tag, 1)) refuse("the reader stopped without an answer");
  if (tag == Reply::Grid) {
    DensityGrid g;
    uint64_t active = 0;
    if (!in.read(&g.size, sizeof g.size) || !in.read(&g.indexOrigin, sizeof g.indexOrigin) ||
        !in.read(&g.indexToWorld, sizeof g.indexToWorld) || !in.read(&g.maxValue, sizeof g.maxValue) ||
        !in.read(&active, sizeof active))
      refuse("the reader's answer was cut short");
    g.activeVoxels = size_t(active);
    g.values.resize(size_t(g.size.x) * size_t(g.size.y) * size_t(g.size.z));
    if (!in.read(g.values.data(), g.values.size() * sizeof(float))) refuse("the reader's answer was cut short");
    return g;
  }
  std::string field, message;
  if (!in.string(field) || !in.string(message)) refuse("the reader's answer was cut short");
  if (tag == Reply::Refused) throw InputError(s.sceneFile, s.jsonPath + field, message);
  refuse(message);
  return {};  // not reached
}
}  // namespace

DensityGrid loadDensityGrid(const VdbSource& s) {
  if (!std::filesystem::exists(s.file))
    throw InputError(s.sceneFile, s.jsonPath + "/vdb", "no such file " + s.file.string());
  if (const std::string bad = checkVdbStructure(s.file); !bad.empty())
    throw InputError(s.sceneFile, s.jsonPath + "/vdb",
                     s.file.string() + " is not an OpenVDB file manylights can read (" + bad + ")");
  return readInChild(s);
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
