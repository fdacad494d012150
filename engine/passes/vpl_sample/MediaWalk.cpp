// Media VPLs by random walks from the spot lights (../shared/DESIGN.md §3 "Media VPLs"; MediaWalk.h).
//
// A walk: pick a light (probability ∝ the luminance of its power), a direction (pdf ∝ f(θ) sin θ, uniform azimuth),
// start with flux Φ = P / p_light; then, up to `depth` times, fly: delta tracking in the medium's box against the
// bricks' majorants, compared with the first Embree surface hit. A real collision first leaves a medium VPL
// (Φ ← Φ·albedo, HG scattering about the current direction); else a surface hit leaves a surface VPL (Φ ← Φ·ρ,
// cosine-weighted about the geometric normal turned toward the path); else the path leaves the scene. Every
// recorded flux is divided by the number of walks N at the end, so each VPL carries P/(N p_light) times its
// path's albedos. The estimator is unbiased for the truncated (depth-vertex) light transport.
#include "passes/vpl_sample/MediaWalk.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <limits>
#include <string>

#include <embree3/rtcore.h>

#include "core/Error.h"
#include "passes/common/ManyLightMath.h"
#include "passes/common/MediaMath.h"
#include "scene/SpotFalloff.h"

namespace ml {
namespace {

constexpr double kPi = 3.14159265358979323846;
// A walk ends when the largest component of its (unnormalised) flux falls below this (W): nothing it could add is
// representable in the renderer's half/float targets. Such a vertex is not recorded.
constexpr double kMinFlux = 1e-30;
// Walks (walks = 0) stop after this many per requested VPL, however few were recorded (a thin or empty medium).
constexpr int64_t kMaxWalksPerVpl = 64;
// A surface vertex's next ray starts this far (relative to the point's magnitude, m) off the surface along the
// normal on the path's side, so that it does not hit the surface it leaves.
constexpr float kSurfaceOffset = 1e-4f;
// Safety net for delta tracking: at most this many tentative collisions per flight (a sane grid needs about
// majorant × box length; 1e4/m over a metre is 1e4). Reaching it counts as a real collision where it stopped.
constexpr int kMaxTrackingSteps = 1 << 24;
// Delta tracking runs brick by brick against each brick's majorant (max over its texels and the one-texel apron
// that trilinear lookups inside it read; media::brickMajorants), the same bricks as media_grid (ML_MEDIA_BRICK in
// glsl/shared/Media.h). On cornell_smoke walk() took 1.7x less time this way than against the grid's single max.
constexpr int kBrick = 8;

// PCG32 (O'Neill 2014): the walk's random numbers after its low-discrepancy start. The same stream on every
// platform (std distributions are not); engine/core has no seeded generator, manylight::pcgHash seeds this one.
struct Pcg32 {
  uint64_t state = 0, inc = 1;
  Pcg32(uint64_t seed, uint64_t sequence) : inc((sequence << 1u) | 1u) {
    next();
    state += seed;
    next();
  }
  uint32_t next() {
    const uint64_t old = state;
    state = old * 6364136223846793005ull + inc;
    const uint32_t xorshifted = uint32_t(((old >> 18u) ^ old) >> 27u);
    const uint32_t rot = uint32_t(old >> 59u);
    return (xorshifted >> rot) | (xorshifted << ((32u - rot) & 31u));
  }
  double uniform() { return double(next()) * (1.0 / 4294967296.0); }  // [0, 1)
};

// The generator of walk j: seeded by hash(seed, j), stream j.
Pcg32 walkRng(uint32_t seed, uint32_t j) {
  const uint32_t a = manylight::pcgHash(seed ^ 0xA511E9B3u);
  const uint32_t b = manylight::pcgHash(a + j * 0x9E3779B9u);
  const uint64_t s = (uint64_t(manylight::pcgHash(b)) << 32u) | manylight::pcgHash(b ^ 0x68E31DA4u);
  return Pcg32(s, j);
}

double radicalInverse(uint32_t i, uint32_t base) {
  const double inv = 1.0 / double(base);
  double f = inv, r = 0.0;
  while (i > 0) {
    r += double(i % base) * f;
    i /= base;
    f *= inv;
  }
  return r;
}

// Point j of the Halton sequence in bases 2, 3, 5 (light, θ, azimuth), rotated by the seed's Cranley–Patterson
// shift: any prefix of walks is stratified, and walk j starts the same way in every frame.
glm::dvec3 walkStart(uint32_t seed, uint32_t j) {
  const uint32_t h = manylight::pcgHash(seed + 0x632BE5ABu);
  glm::dvec3 u(radicalInverse(j, 2), radicalInverse(j, 3), radicalInverse(j, 5));
  for (int d = 0; d < 3; ++d) {
    u[d] += double(manylight::pcgHash(h + uint32_t(d)) >> 8) * (1.0 / 16777216.0);
    u[d] -= std::floor(u[d]);
    u[d] = std::min(u[d], 1.0 - 1e-16);
  }
  return u;
}

double luminance(const glm::dvec3& c) { return 0.2126 * c.r + 0.7152 * c.g + 0.0722 * c.b; }
bool finite(const glm::dvec3& v) { return std::isfinite(v.x) && std::isfinite(v.y) && std::isfinite(v.z); }
double maxComponent(const glm::dvec3& v) { return std::max({v.x, v.y, v.z}); }
glm::vec3 clampAlbedo(glm::vec3 a) {
  for (int c = 0; c < 3; ++c) a[c] = std::isfinite(a[c]) ? std::clamp(a[c], 0.0f, 1.0f) : 0.0f;
  return a;
}
glm::vec3 safeUnit(const glm::vec3& v, const glm::vec3& fallback) {
  const float l = glm::length(v);
  return (l > 1e-20f && std::isfinite(l)) ? v / l : fallback;
}

glm::vec3 aroundAxis(const glm::vec3& axis, double cosTheta, double phi) {
  const double sinTheta = std::sqrt(std::max(0.0, 1.0 - cosTheta * cosTheta));
  glm::dvec3 t, b;
  const glm::dvec3 n(axis);
  manylight::orthonormalFrame(n, t, b);
  const glm::dvec3 d = cosTheta * n + sinTheta * (std::cos(phi) * t + std::sin(phi) * b);
  return safeUnit(glm::vec3(d), axis);
}

// One spot light as the walk samples it: power P = I · 2π ∫_0^c f(θ) sin θ dθ (spotTotalPower) and directions with
// pdf ∝ f(θ) sin θ: 1 − cos θ inverted in the beam, the ramp's ∫ (c − t) sin t dt = [−(c − t) cos t − sin t]
// inverted by safeguarded Newton. Then I f(θ) / pdf(ω) = P for every direction.
struct SpotSampler {
  glm::vec3 position{0.0f}, axis{0.0f, -1.0f, 0.0f};
  glm::dvec3 power{0.0};
  double beam = 0.0, cutoff = 0.0, areaBeam = 0.0, areaRamp = 0.0;

  explicit SpotSampler(const SpotLight& light) {
    position = light.position;
    axis = safeUnit(light.direction, glm::vec3(0.0f, -1.0f, 0.0f));
    SpotLight l = light;
    l.cutoffAngleDeg = std::isfinite(l.cutoffAngleDeg) ? std::clamp(l.cutoffAngleDeg, 0.0f, 180.0f) : 0.0f;
    l.beamWidthDeg = std::isfinite(l.beamWidthDeg) ? std::clamp(l.beamWidthDeg, 0.0f, l.cutoffAngleDeg) : 0.0f;
    cutoff = glm::radians(double(l.cutoffAngleDeg));
    beam = glm::radians(double(l.beamWidthDeg));
    areaBeam = 1.0 - std::cos(beam);
    if (cutoff > beam) areaRamp = ((cutoff - beam) * std::cos(beam) - (std::sin(cutoff) - std::sin(beam))) / (cutoff - beam);
    power = glm::dvec3(spotTotalPower(l));
    if (!finite(power) || glm::any(glm::lessThan(power, glm::dvec3(0.0))) || !(areaBeam + areaRamp > 0.0))
      power = glm::dvec3(0.0);
  }

  double rampIntegral(double theta) const {  // ∫_beam^θ (c − t) sin t dt
    auto g = [&](double t) { return -(cutoff - t) * std::cos(t) - std::sin(t); };
    return g(theta) - g(beam);
  }

  double sampleCosTheta(double u) const {
    const double x = u * (areaBeam + areaRamp);
    if (x < areaBeam || !(areaRamp > 0.0)) return std::clamp(1.0 - x, std::cos(cutoff), 1.0);
    const double target = (x - areaBeam) * (cutoff - beam);
    double lo = beam, hi = cutoff, theta = 0.5 * (lo + hi);
    for (int i = 0; i < 64; ++i) {
      const double h = rampIntegral(theta) - target;
      if (h < 0.0) lo = theta; else hi = theta;
      const double slope = (cutoff - theta) * std::sin(theta);
      double next = slope > 0.0 ? theta - h / slope : 0.5 * (lo + hi);
      if (!(next > lo && next < hi)) next = 0.5 * (lo + hi);
      if (std::abs(next - theta) < 1e-13) {
        theta = next;
        break;
      }
      theta = next;
    }
    return std::cos(theta);
  }
};

struct Vertex {
  glm::vec3 position{0.0f}, axis{0.0f};
  glm::dvec3 flux{0.0};  // unnormalised (P / p_light times the albedos)
  int order = 1;
  bool medium = false, recordable = false;
};

}  // namespace

double sampleHgCosTheta(double g, double u) {
  g = std::isfinite(g) ? std::clamp(g, -1.0, 1.0) : 0.0;
  u = std::isfinite(u) ? std::clamp(u, 0.0, 1.0) : 0.5;
  if (std::abs(g) < 1e-3) return std::clamp(1.0 - 2.0 * u, -1.0, 1.0);
  if (std::abs(g) >= 1.0 - 1e-6) return g > 0.0 ? 1.0 : -1.0;
  const double s = (1.0 - g * g) / (1.0 - g + 2.0 * g * u);
  return std::clamp((1.0 + g * g - s * s) / (2.0 * g), -1.0, 1.0);
}

glm::vec3 sampleHgDirection(const glm::vec3& dir, double g, double u1, double u2) {
  const glm::vec3 axis = safeUnit(dir, glm::vec3(0.0f, 0.0f, 1.0f));
  return aroundAxis(axis, sampleHgCosTheta(g, u1), 2.0 * kPi * u2);
}

struct MediaWalker::Impl {
  const Scene& scene;
  RTCDevice device = nullptr;
  RTCScene rtc = nullptr;
  std::vector<glm::vec3> albedoByGeometry;  // material albedo factor of each Embree geometry (geomID)

  // Medium 0's density grid, copied (x fastest), and world -> uvw as a linear part and an offset.
  bool hasGrid = false;
  std::vector<float> density;
  glm::ivec3 size{0};
  glm::vec3 sizef{0.0f};
  glm::mat3 uvwLinear{1.0f};
  glm::vec3 uvwOffset{0.0f};
  float maxDensity = 0.0f;
  std::vector<float> brickMax;  // density majorant of each kBrick³ brick (x fastest)
  glm::ivec3 bricks{0};

  explicit Impl(const Scene& s) : scene(s) {}
  ~Impl() {
    if (rtc) rtcReleaseScene(rtc);
    if (device) rtcReleaseDevice(device);
  }

  struct Hit {
    float t = std::numeric_limits<float>::infinity();
    glm::vec3 ng{0.0f};
    unsigned geomID = RTC_INVALID_GEOMETRY_ID;
  };
  bool cast(const glm::vec3& o, const glm::vec3& d, float tnear, float tfar, Hit* hit) const {
    RTCIntersectContext context;
    rtcInitIntersectContext(&context);
    RTCRayHit rh{};
    rh.ray.org_x = o.x;
    rh.ray.org_y = o.y;
    rh.ray.org_z = o.z;
    rh.ray.dir_x = d.x;
    rh.ray.dir_y = d.y;
    rh.ray.dir_z = d.z;
    rh.ray.tnear = tnear;
    rh.ray.tfar = tfar;
    rh.ray.mask = 0xFFFFFFFFu;
    rh.ray.flags = 0;
    rh.hit.geomID = RTC_INVALID_GEOMETRY_ID;
    rh.hit.instID[0] = RTC_INVALID_GEOMETRY_ID;
    rtcIntersect1(rtc, &context, &rh);
    if (rh.hit.geomID == RTC_INVALID_GEOMETRY_ID) return false;
    hit->t = rh.ray.tfar;
    hit->ng = glm::vec3(rh.hit.Ng_x, rh.hit.Ng_y, rh.hit.Ng_z);
    hit->geomID = rh.hit.geomID;
    return true;
  }

  // Trilinear density at uvw, as the 3D texture (texel centres at (i + 0.5)/size, clamped to the edge).
  float densityAt(const glm::vec3& uvw) const {
    const glm::vec3 p = uvw * sizef - 0.5f;
    const glm::vec3 b = glm::floor(p);
    const glm::vec3 f = glm::clamp(p - b, 0.0f, 1.0f);
    const glm::ivec3 base(b);
    const glm::ivec3 i0 = glm::clamp(base, glm::ivec3(0), size - 1);
    const glm::ivec3 i1 = glm::clamp(base + 1, glm::ivec3(0), size - 1);
    const size_t sx = 1, sy = size_t(size.x), sz = size_t(size.x) * size_t(size.y);
    const size_t x0 = size_t(i0.x) * sx, x1 = size_t(i1.x) * sx, y0 = size_t(i0.y) * sy, y1 = size_t(i1.y) * sy,
                 z0 = size_t(i0.z) * sz, z1 = size_t(i1.z) * sz;
    const float* v = density.data();
    const float c00 = v[z0 + y0 + x0] + f.x * (v[z0 + y0 + x1] - v[z0 + y0 + x0]);
    const float c10 = v[z0 + y1 + x0] + f.x * (v[z0 + y1 + x1] - v[z0 + y1 + x0]);
    const float c01 = v[z1 + y0 + x0] + f.x * (v[z1 + y0 + x1] - v[z1 + y0 + x0]);
    const float c11 = v[z1 + y1 + x0] + f.x * (v[z1 + y1 + x1] - v[z1 + y1 + x0]);
    const float c0 = c00 + f.y * (c10 - c00), c1 = c01 + f.y * (c11 - c01);
    return c0 + f.z * (c1 - c0);
  }

  // Delta tracking of the ray o + t d (d unit) over t in [0, tEnd): the distance of the first real collision, or
  // +inf. σ_t = scale · density. The ray is clipped to the grid's box and walked through the bricks (3D DDA in
  // texel space); in each brick the tentative collisions are exponential with the brick's majorant, restarted at
  // the brick's far side (the exponential is memoryless, so this is exact).
  float track(const glm::vec3& o, const glm::vec3& d, float tEnd, float scale, Pcg32& rng) const {
    constexpr float kInf = std::numeric_limits<float>::infinity();
    const glm::vec3 u0 = uvwLinear * o + uvwOffset, du = uvwLinear * d;
    double t0 = 0.0, t1 = double(tEnd);
    for (int a = 0; a < 3; ++a) {
      if (std::abs(du[a]) < 1e-30f) {
        if (u0[a] < 0.0f || u0[a] > 1.0f) return kInf;
        continue;
      }
      const double inv = 1.0 / double(du[a]);
      double ta = (0.0 - double(u0[a])) * inv, tb = (1.0 - double(u0[a])) * inv;
      if (ta > tb) std::swap(ta, tb);
      t0 = std::max(t0, ta);
      t1 = std::min(t1, tb);
    }
    if (!(t0 < t1)) return kInf;
    // Texel space: x(t) = p0 + t dp, the grid's box is [0, size].
    const glm::dvec3 p0 = glm::dvec3(u0) * glm::dvec3(size), dp = glm::dvec3(du) * glm::dvec3(size);
    glm::ivec3 cell, step;
    glm::dvec3 tNext, tDelta;
    const glm::dvec3 start = p0 + t0 * dp;
    for (int a = 0; a < 3; ++a) {
      cell[a] = std::clamp(int(std::floor(start[a] / kBrick)), 0, bricks[a] - 1);
      if (dp[a] > 0.0) {
        step[a] = 1;
        tNext[a] = (double((cell[a] + 1) * kBrick) - p0[a]) / dp[a];
        tDelta[a] = double(kBrick) / dp[a];
      } else if (dp[a] < 0.0) {
        step[a] = -1;
        tNext[a] = (double(cell[a] * kBrick) - p0[a]) / dp[a];
        tDelta[a] = -double(kBrick) / dp[a];
      } else {
        step[a] = 0;
        tNext[a] = std::numeric_limits<double>::infinity();
        tDelta[a] = std::numeric_limits<double>::infinity();
      }
    }
    double t = t0;
    int steps = 0;
    while (t < t1) {
      const int axis = (tNext.x <= tNext.y && tNext.x <= tNext.z) ? 0 : (tNext.y <= tNext.z ? 1 : 2);
      const double segmentEnd = std::min(tNext[axis], t1);
      const double majorant =
          double(scale) * double(brickMax[(size_t(cell.z) * size_t(bricks.y) + size_t(cell.y)) * size_t(bricks.x) + size_t(cell.x)]);
      if (majorant > 0.0) {
        while (true) {
          const double next = t - std::log(1.0 - rng.uniform()) / majorant;
          if (!(next < segmentEnd)) break;
          const bool stuck = !(next > t) || ++steps >= kMaxTrackingSteps;
          t = next;
          const glm::vec3 uvw = u0 + float(t) * du;
          const double sigma = double(scale) * double(densityAt(uvw));
          if (rng.uniform() * majorant < sigma || stuck) return float(t);
        }
      }
      t = std::max(t, segmentEnd);
      if (!(segmentEnd < t1)) break;
      cell[axis] += step[axis];
      if (cell[axis] < 0 || cell[axis] >= bricks[axis]) break;
      tNext[axis] += tDelta[axis];
    }
    return kInf;
  }
};

MediaWalker::MediaWalker(const Scene& scene) : mImpl(std::make_unique<Impl>(scene)) {
  Impl& m = *mImpl;
  m.device = rtcNewDevice(nullptr);
  if (!m.device) throw RuntimeError("Embree: rtcNewDevice failed (error " + std::to_string(int(rtcGetDeviceError(nullptr))) + ")");
  m.rtc = rtcNewScene(m.device);
  rtcSetSceneFlags(m.rtc, RTC_SCENE_FLAG_ROBUST);  // watertight enough that walks do not leak through shared edges
  rtcSetSceneBuildQuality(m.rtc, RTC_BUILD_QUALITY_HIGH);
  for (const Mesh& mesh : scene.meshes) {
    std::vector<uint32_t> tris;
    tris.reserve(mesh.indices.size());
    for (size_t t = 0; t + 2 < mesh.indices.size(); t += 3) {
      bool ok = true;
      for (int c = 0; c < 3; ++c) {
        const uint32_t i = mesh.indices[t + size_t(c)];
        ok = ok && i < mesh.positions.size() && std::isfinite(mesh.positions[i].x) &&
             std::isfinite(mesh.positions[i].y) && std::isfinite(mesh.positions[i].z);
      }
      if (!ok) continue;  // a bad index or a non-finite vertex: the triangle is not cast against
      tris.insert(tris.end(), mesh.indices.begin() + std::ptrdiff_t(t), mesh.indices.begin() + std::ptrdiff_t(t + 3));
    }
    if (tris.empty()) continue;
    RTCGeometry geometry = rtcNewGeometry(m.device, RTC_GEOMETRY_TYPE_TRIANGLE);
    auto* vertices = static_cast<float*>(rtcSetNewGeometryBuffer(geometry, RTC_BUFFER_TYPE_VERTEX, 0,
                                                                 RTC_FORMAT_FLOAT3, 3 * sizeof(float),
                                                                 mesh.positions.size()));
    auto* indices = static_cast<uint32_t*>(rtcSetNewGeometryBuffer(geometry, RTC_BUFFER_TYPE_INDEX, 0,
                                                                   RTC_FORMAT_UINT3, 3 * sizeof(uint32_t),
                                                                   tris.size() / 3));
    if (!vertices || !indices) {
      rtcReleaseGeometry(geometry);
      throw RuntimeError("Embree: could not allocate the buffers of " + mesh.name);
    }
    for (size_t i = 0; i < mesh.positions.size(); ++i)
      for (int c = 0; c < 3; ++c) vertices[3 * i + size_t(c)] = mesh.positions[i][c];
    std::copy(tris.begin(), tris.end(), indices);
    rtcCommitGeometry(geometry);
    const unsigned id = rtcAttachGeometry(m.rtc, geometry);
    rtcReleaseGeometry(geometry);
    if (m.albedoByGeometry.size() <= id) m.albedoByGeometry.resize(id + 1, glm::vec3(0.0f));
    // The material's albedo factor only: albedo textures are ignored (a walk carries one RGB flux per path and
    // has no UVs at hand; the factor is the textured surface's mean only when the texture averages to white).
    const Material fallback;
    const Material& material = (mesh.material >= 0 && size_t(mesh.material) < scene.materials.size())
                                   ? scene.materials[size_t(mesh.material)]
                                   : fallback;
    m.albedoByGeometry[id] = clampAlbedo(material.albedo);
  }
  rtcCommitScene(m.rtc);
  const RTCError error = rtcGetDeviceError(m.device);
  if (error != RTC_ERROR_NONE) throw RuntimeError("Embree: building the scene failed (error " + std::to_string(int(error)) + ")");

  if (!scene.media.empty()) {
    const DensityGrid& g = scene.media[0].grid;
    const size_t n = size_t(std::max(g.size.x, 0)) * size_t(std::max(g.size.y, 0)) * size_t(std::max(g.size.z, 0));
    if (n > 0 && g.values.size() == n) {
      m.hasGrid = true;
      m.size = g.size;
      m.sizef = glm::vec3(g.size);
      m.density.resize(n);
      for (size_t i = 0; i < n; ++i) {
        const float v = g.values[i];
        m.density[i] = (std::isfinite(v) && v > 0.0f) ? v : 0.0f;  // σ_t ≥ 0 keeps delta tracking valid
        m.maxDensity = std::max(m.maxDensity, m.density[i]);
      }
      m.brickMax = media::brickMajorants(m.density, m.size, kBrick, &m.bricks);
      const glm::mat4 w = g.worldToUvw();
      m.uvwLinear = glm::mat3(w);
      m.uvwOffset = glm::vec3(w[3]);
      bool ok = std::isfinite(m.uvwOffset.x) && std::isfinite(m.uvwOffset.y) && std::isfinite(m.uvwOffset.z);
      for (int c = 0; c < 3; ++c)
        for (int r = 0; r < 3; ++r) ok = ok && std::isfinite(m.uvwLinear[c][r]);
      if (!ok) m.hasGrid = false;  // a singular transform: no medium
    }
  }
}

MediaWalker::~MediaWalker() = default;

float MediaWalker::intersect(glm::vec3 o, glm::vec3 d, float tMin, float tMax) const {
  constexpr float kInf = std::numeric_limits<float>::infinity();
  if (!(tMin < tMax) || !(glm::dot(d, d) > 0.0f)) return kInf;
  Impl::Hit hit;
  if (!mImpl->cast(o, d, std::max(tMin, 0.0f), tMax, &hit)) return kInf;
  return hit.t > tMin && hit.t < tMax ? hit.t : kInf;
}

MediaWalkResult MediaWalker::walk(const MediaWalkOptions& options) const {
  const auto start = std::chrono::steady_clock::now();
  const Impl& m = *mImpl;
  const Scene& scene = m.scene;
  MediaWalkResult result;
  const int depth = std::max(options.depth, 0);
  const int maxVpls = std::max(options.maxVpls, 0);
  result.fluxByOrder.assign(size_t(depth), glm::dvec3(0.0));
  result.allFluxByOrder.assign(size_t(depth), glm::dvec3(0.0));
  auto finish = [&]() {
    result.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
    return result;
  };

  // The medium's parameters of this frame.
  bool medium = m.hasGrid && !scene.media.empty();
  float scale = 0.0f;
  glm::dvec3 mediumAlbedo(0.0);
  double g = 0.0, majorant = 0.0;
  if (medium) {
    const Medium& md = scene.media[0];
    scale = std::isfinite(md.sigmaTScale) ? std::max(md.sigmaTScale, 0.0f) : 0.0f;
    mediumAlbedo = glm::dvec3(clampAlbedo(md.albedo));
    g = std::isfinite(md.g) ? std::clamp(double(md.g), -1.0, 1.0) : 0.0;
    majorant = double(scale) * double(m.maxDensity);
    medium = majorant > 0.0 && std::isfinite(majorant);
  }

  // The lights and their selection CDF by the luminance of their power.
  std::vector<SpotSampler> lights;
  std::vector<double> cdf;
  double total = 0.0;
  for (const SpotLight& l : scene.lights) {
    SpotSampler s(l);
    const double w = std::max(luminance(s.power), 0.0);
    if (!(w > 0.0) || !std::isfinite(w)) continue;
    lights.push_back(s);
    total += w;
    cdf.push_back(total);
  }
  const bool explicitCount = options.walks > 0;
  if (lights.empty() || !(total > 0.0) || !std::isfinite(total) || depth == 0) {
    result.walks = explicitCount ? options.walks : 0;
    return finish();
  }
  // Without a medium nothing but all-surface paths exists: with skipSurfacePrefix none can be recorded.
  if (!explicitCount && !medium && options.skipSurfacePrefix) return finish();
  const int64_t walkLimit = explicitCount ? int64_t(options.walks) : kMaxWalksPerVpl * int64_t(maxVpls);

  std::vector<Vertex> path;
  path.reserve(size_t(depth));
  std::vector<glm::dvec3> recordedFlux;  // unnormalised, parallel to result.vpls
  int64_t completed = 0;
  for (int64_t j = 0; j < walkLimit; ++j) {
    const uint32_t walkIndex = uint32_t(j);
    const glm::dvec3 u = walkStart(options.seed, walkIndex);
    Pcg32 rng = walkRng(options.seed, walkIndex);

    // The light and its direction.
    const double target = u.x * total;
    const size_t li = std::min(size_t(std::upper_bound(cdf.begin(), cdf.end(), target) - cdf.begin()), lights.size() - 1);
    const SpotSampler& light = lights[li];
    const double pLight = (cdf[li] - (li > 0 ? cdf[li - 1] : 0.0)) / total;
    glm::dvec3 flux = light.power / pLight;
    glm::vec3 position = light.position;
    glm::vec3 dir = aroundAxis(light.axis, light.sampleCosTheta(u.y), 2.0 * kPi * u.z);

    path.clear();
    bool hadMedium = false;
    for (int k = 1; k <= depth; ++k) {
      Impl::Hit hit;
      const bool surface = m.cast(position, dir, 0.0f, std::numeric_limits<float>::infinity(), &hit);
      const float tCollision = medium ? m.track(position, dir, hit.t, scale, rng)
                                      : std::numeric_limits<float>::infinity();
      Vertex v;
      v.order = k;
      if (tCollision < hit.t) {
        v.position = position + tCollision * dir;
        v.axis = dir;
        v.medium = true;
        v.flux = flux * mediumAlbedo;
        hadMedium = true;
      } else if (surface) {
        v.position = position + hit.t * dir;
        glm::vec3 n = safeUnit(hit.ng, -dir);
        if (glm::dot(n, dir) > 0.0f) n = -n;
        v.axis = n;
        v.medium = false;
        v.flux = flux * glm::dvec3(hit.geomID < m.albedoByGeometry.size() ? m.albedoByGeometry[hit.geomID] : glm::vec3(0.0f));
      } else {
        break;  // the path leaves the scene
      }
      if (!(maxComponent(v.flux) >= kMinFlux) || !finite(v.flux) ||
          !std::isfinite(v.position.x + v.position.y + v.position.z))
        break;
      v.recordable = hadMedium || !options.skipSurfacePrefix;
      path.push_back(v);
      flux = v.flux;
      if (k == depth) break;
      // The next direction and origin.
      const double u1 = rng.uniform(), u2 = rng.uniform();
      if (v.medium) {
        dir = sampleHgDirection(dir, g, u1, u2);
        position = v.position;
      } else {
        dir = aroundAxis(v.axis, std::sqrt(std::max(0.0, 1.0 - u1)), 2.0 * kPi * u2);  // cosine-weighted
        const float magnitude = std::max({std::abs(v.position.x), std::abs(v.position.y), std::abs(v.position.z)});
        position = v.position + v.axis * (kSurfaceOffset * (1.0f + magnitude));
      }
    }

    int recordable = 0;
    for (const Vertex& v : path) recordable += v.recordable ? 1 : 0;
    if (!explicitCount && result.vpls.size() + size_t(recordable) > size_t(maxVpls)) break;  // dropped: it does not fit
    ++completed;
    for (const Vertex& v : path) {
      result.allFluxByOrder[size_t(v.order - 1)] += v.flux;
      if (!v.recordable || result.vpls.size() >= size_t(maxVpls)) continue;
      WalkVpl w;
      w.position = v.position;
      w.axis = v.axis;
      w.order = v.order;
      w.medium = v.medium;
      result.vpls.push_back(w);
      recordedFlux.push_back(v.flux);
    }
  }

  result.walks = int(completed);
  if (completed > 0) {
    const double inv = 1.0 / double(completed);
    for (size_t i = 0; i < result.vpls.size(); ++i) {
      const glm::dvec3 f = recordedFlux[i] * inv;
      result.vpls[i].flux = glm::vec3(f);
      result.fluxByOrder[size_t(result.vpls[i].order - 1)] += f;
    }
    for (glm::dvec3& f : result.allFluxByOrder) f *= inv;
  }
  return finish();
}

}  // namespace ml
