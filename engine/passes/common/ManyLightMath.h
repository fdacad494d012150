#pragma once
// CPU twins of the many-light formulas (engine/README.md, Formulas) used by the VPL passes' shaders: the robust frame, the
// paraboloid map, the exact solid angle of a perspective texel, the bounded and residual geometry terms, and the
// VPL sampler (stratified points warped through a weight pyramid). The unit tests check these against closed
// forms; the GPU tests check the shaders against these.
#include <algorithm>
#include <cmath>
#include <cstdint>
#include <vector>

#include <glm/glm.hpp>

namespace ml::manylight {

// ---- frames and maps ---------------------------------------------------------------------------------------

// Duff et al. 2017: an orthonormal, right-handed (t, b, n) for any unit n (glsl/common/frame.glsl).
inline void orthonormalFrame(const glm::dvec3& n, glm::dvec3& t, glm::dvec3& b) {
  const double s = n.z >= 0.0 ? 1.0 : -1.0;
  const double a = -1.0 / (s + n.z);
  const double c = n.x * n.y * a;
  t = {1.0 + s * n.x * n.x * a, s * c, -s * n.x};
  b = {c, s + n.y * n.y * a, -n.y};
}

inline glm::dvec2 paraboloidFromDirection(const glm::dvec3& d) { return glm::dvec2(d) / (1.0 + d.z); }
inline glm::dvec3 directionFromParaboloid(const glm::dvec2& uv) {
  const double r2 = glm::dot(uv, uv);
  return glm::dvec3(2.0 * uv.x, 2.0 * uv.y, 1.0 - r2) / (1.0 + r2);
}
// dω / (du dv) at uv.
inline double paraboloidSolidAngleDensity(const glm::dvec2& uv) {
  const double q = 1.0 + glm::dot(uv, uv);
  return 4.0 / (q * q);
}

// Exact solid angle of the rectangle [x0,x1]×[y0,y1] on the plane at unit distance in front of the eye.
inline double rectangleSolidAngle(double x0, double x1, double y0, double y1) {
  auto f = [](double x, double y) { return std::atan(x * y / std::sqrt(1.0 + x * x + y * y)); };
  return f(x1, y1) - f(x0, y1) - f(x1, y0) + f(x0, y0);
}
// Solid angle of texel (i, j) of a square perspective map with `resolution` texels a side and half-angle tangent
// `tanHalfFov` (glsl/passes/rsm/rsm.frag integrates the same by Gauss–Legendre).
inline double perspectiveTexelSolidAngle(int i, int j, int resolution, double tanHalfFov) {
  const double step = 2.0 * tanHalfFov / resolution;
  const double x0 = -tanHalfFov + step * i, y0 = -tanHalfFov + step * j;
  return rectangleSolidAngle(x0, x0 + step, y0, y0 + step);
}

// ---- geometry term ----------------------------------------------------------------------------------------

// Receivers nearer to a VPL than this get nothing from it: the direction between them is undefined and the
// point is a set of measure zero (m²). Matches ML_VPL_MIN_DISTANCE2 in glsl/passes/vpl_gather/gather.frag.
inline constexpr double kVplMinDistance2 = 1e-10;

// G = cos⁺θ_x cos⁺θ_y / ‖x − y‖²; zero for coincident points.
inline double geometryTerm(const glm::dvec3& x, const glm::dvec3& nx, const glm::dvec3& y, const glm::dvec3& ny) {
  const glm::dvec3 d = y - x;
  const double d2 = glm::dot(d, d);
  if (!(d2 > kVplMinDistance2)) return 0.0;
  const glm::dvec3 w = d / std::sqrt(d2);
  return std::max(0.0, glm::dot(nx, w)) * std::max(0.0, -glm::dot(ny, w)) / d2;
}
inline double boundedG(double g, double bound) { return std::min(g, bound); }
inline double residualG(double g, double bound) { return std::max(g - bound, 0.0); }

// ---- random numbers and stratified points ------------------------------------------------------------------

// PCG hash (Jarzynski & Olano 2020): seeds -> well-mixed 32-bit values. Same in glsl/passes/vpl_sample.
inline uint32_t pcgHash(uint32_t v) {
  const uint32_t state = v * 747796405u + 2891336453u;
  const uint32_t word = ((state >> ((state >> 28u) + 4u)) ^ state) * 277803737u;
  return (word >> 22u) ^ word;
}
// A float in [0, 1) from a hash (24 bits).
inline float unitFloat(uint32_t h) { return float(h >> 8) * (1.0f / 16777216.0f); }

inline float radicalInverse2(uint32_t i) {
  i = (i << 16u) | (i >> 16u);
  i = ((i & 0x55555555u) << 1u) | ((i & 0xAAAAAAAAu) >> 1u);
  i = ((i & 0x33333333u) << 2u) | ((i & 0xCCCCCCCCu) >> 2u);
  i = ((i & 0x0F0F0F0Fu) << 4u) | ((i & 0xF0F0F0F0u) >> 4u);
  i = ((i & 0x00FF00FFu) << 8u) | ((i & 0xFF00FF00u) >> 8u);
  return float(i >> 8) * (1.0f / 16777216.0f);
}

// Point i of n of a Hammersley set, rotated (Cranley–Patterson) by `shift`: every point is uniform on [0,1)²
// over random shifts (so the sampler is unbiased) and the set stays stratified.
inline glm::vec2 shiftedHammersley(uint32_t i, uint32_t n, glm::vec2 shift) {
  glm::vec2 u((float(i) + 0.5f) / float(n), radicalInverse2(i));
  u += shift;
  return u - glm::floor(u);
}

// The per-bounce random shift and source offset of vpl_sample, from vpl_sample.seed.
struct BounceRandom {
  glm::vec2 shift{0.0f};
  float sourceOffset = 0.0f;  // in [0, 1): which VPLs of the previous bounce continue the paths
};
inline BounceRandom bounceRandom(uint32_t seed, int bounce) {
  const uint32_t h = pcgHash(seed * 4u + uint32_t(bounce) + 0x9E3779B9u);
  return {{unitFloat(pcgHash(h)), unitFloat(pcgHash(h + 1u))}, unitFloat(pcgHash(h + 2u))};
}

// ---- VPL counts per bounce -------------------------------------------------------------------------------

// vpl_sample.count split over the bounces in proportion 1 : 1/2 : 1/4 : 1/8 (each bounce carries less energy:
// a factor ρ, about 1/2 in typical interiors), at least one VPL each. Sums to `total`.
inline std::vector<int> vplCountsPerBounce(int total, int bounces) {
  std::vector<int> counts(size_t(std::max(bounces, 1)), 1);
  if (total <= bounces) {
    counts.assign(size_t(bounces), 0);
    for (int i = 0; i < total; ++i) counts[size_t(i)] = 1;
    return counts;
  }
  double weightSum = 0.0;
  for (int b = 0; b < bounces; ++b) weightSum += std::ldexp(1.0, -b);
  int assigned = 0;
  for (int b = 1; b < bounces; ++b) {
    counts[size_t(b)] = std::max(1, int(std::floor(total * std::ldexp(1.0, -b) / weightSum)));
    assigned += counts[size_t(b)];
  }
  counts[0] = total - assigned;
  return counts;
}

// The infinite-bounce tail (vpl_sample.tail): the last bounce's VPLs also stand for every bounce after it, whose
// flux is assumed to fall off geometrically at the ratio of the last two bounces. Per channel r = Φ_B / Φ_{B−1}
// (0 when Φ_{B−1} is 0), clamped to [0, maxRatio] (< 1); the last bounce's flux is multiplied by 1 / (1 − r).
// Exact where every bounce keeps the same fraction of the flux (an integrating sphere: r = ρ). The GPU twin is
// glsl/passes/vpl_sample/tail.comp.
inline glm::dvec3 tailScale(const glm::dvec3& previous, const glm::dvec3& last, double maxRatio) {
  glm::dvec3 scale(1.0);
  for (int c = 0; c < 3; ++c) {
    const double r = previous[c] > 0.0 ? std::clamp(last[c] / previous[c], 0.0, maxRatio) : 0.0;
    scale[c] = 1.0 / (1.0 - r);
  }
  return scale;
}

// Which VPL of the previous bounce (of `previousCount`) source s of `sources` continues: stratified with one
// random offset, so each previous VPL is chosen with probability sources / previousCount; its flux is scaled by
// the inverse of that.
inline int bounceSourceIndex(int s, int sources, int previousCount, float offset) {
  const double x = (double(s) + double(offset)) * double(previousCount) / double(sources);
  return std::min(previousCount - 1, int(std::floor(x)));
}

// ---- the weight pyramid and the warp -------------------------------------------------------------------------

// Weights of one RSM layer padded to a power-of-two square, with every coarser level as the sum of its 2×2
// children (level 0 finest). The GPU keeps the same numbers in one storage buffer (vpl_sample).
struct WeightPyramid {
  int size = 1;                            // level-0 width = height (power of two)
  std::vector<std::vector<double>> levels;  // levels[l] is (size >> l)² values, row-major

  static WeightPyramid build(const std::vector<double>& weights, int width, int height) {
    WeightPyramid p;
    while (p.size < std::max(width, height)) p.size *= 2;
    std::vector<double> level0(size_t(p.size) * p.size, 0.0);
    for (int y = 0; y < height; ++y)
      for (int x = 0; x < width; ++x) level0[size_t(y) * p.size + x] = weights[size_t(y) * width + x];
    p.levels.push_back(std::move(level0));
    for (int s = p.size / 2; s >= 1; s /= 2) {
      const std::vector<double>& fine = p.levels.back();
      std::vector<double> coarse(size_t(s) * s);
      for (int y = 0; y < s; ++y)
        for (int x = 0; x < s; ++x) {
          const size_t f = size_t(2 * y) * (2 * s) + 2 * x;
          coarse[size_t(y) * s + x] = fine[f] + fine[f + 1] + fine[f + 2 * s] + fine[f + 2 * s + 1];
        }
      p.levels.push_back(std::move(coarse));
    }
    return p;
  }
  double total() const { return levels.back()[0]; }
  double at(int level, int x, int y) const { return levels[size_t(level)][size_t(y) * (size >> level) + x]; }
};

// Splits u in [0,1) between two weights: returns true for the second and rescales u to [0,1) within it.
inline bool warpSplit(float& u, double w0, double w1) {
  const double sum = w0 + w1;
  const float p0 = sum > 0.0 ? float(w0 / sum) : 0.5f;
  bool second;
  if (u < p0) {
    u = u / p0;
    second = false;
  } else {
    u = (u - p0) / (1.0f - p0);
    second = true;
  }
  u = std::min(std::max(u, 0.0f), 0.99999994f);
  return second;
}

// Descends the pyramid from the top with u; returns the level-0 texel (x, y). Its probability is weight/total.
inline glm::ivec2 warpThroughPyramid(const WeightPyramid& p, glm::vec2 u) {
  glm::ivec2 t(0);
  for (int level = int(p.levels.size()) - 2; level >= 0; --level) {
    const int x = 2 * t.x, y = 2 * t.y;
    const double w00 = p.at(level, x, y), w10 = p.at(level, x + 1, y);
    const double w01 = p.at(level, x, y + 1), w11 = p.at(level, x + 1, y + 1);
    const bool right = warpSplit(u.x, w00 + w01, w10 + w11);
    const bool up = right ? warpSplit(u.y, w10, w11) : warpSplit(u.y, w00, w01);
    t = {x + (right ? 1 : 0), y + (up ? 1 : 0)};
  }
  return t;
}

// One sampled VPL of the CPU sampler: its layer and texel, and the factor Φ_i / Φ_p = 1 / (N P_p).
struct SampledTexel {
  int layer = -1;
  glm::ivec2 texel{0};
  double fluxScale = 0.0;
};

// The CPU twin of vpl_sample's warp over several layers: layer chosen by its total weight with u.x, then the
// pyramid. Unused (zero total weight) gives layer -1.
inline SampledTexel sampleTexel(const std::vector<WeightPyramid>& layers, glm::vec2 u, int count) {
  double total = 0.0;
  int lastLit = -1;
  for (size_t i = 0; i < layers.size(); ++i) {
    total += layers[i].total();
    if (layers[i].total() > 0.0) lastLit = int(i);
  }
  SampledTexel s;
  if (!(total > 0.0)) return s;
  // Rounding can leave u.x past the last cumulative bound: the last layer with any weight takes it.
  int layer = lastLit;
  double before = 0.0;
  for (size_t i = 0; i < layers.size(); ++i) {
    const double w = layers[i].total();
    if (w > 0.0 && double(u.x) < (before + w) / total) {
      layer = int(i);
      break;
    }
    before += w;
  }
  const double w = layers[size_t(layer)].total();
  u.x = std::min(std::max(float((double(u.x) - before / total) * total / w), 0.0f), 0.99999994f);
  s.layer = layer;
  s.texel = warpThroughPyramid(layers[size_t(layer)], u);
  const double wp = layers[size_t(layer)].at(0, s.texel.x, s.texel.y);
  s.fluxScale = wp > 0.0 ? total / (double(count) * wp) : 0.0;
  if (!(wp > 0.0)) s.layer = -1;
  return s;
}

// Layer-stratified sampling (vpl_sample.temporal = coherent, further bounces): VPL i of N belongs to layer
// l = floor(i L / N), whose VPLs are i in [ceil(l N / L), ceil((l + 1) N / L)); within it VPL j of its n_l is point j
// of the shifted Hammersley set of n_l points warped through that layer's pyramid, with Φ_i = Φ_p W_l / (n_l w_p)
// (each layer's VPLs carry its weight W_l: unbiased, and a VPL never changes source).
struct LayerStratum {
  int layer = 0, index = 0, count = 0;  // the layer, this VPL's place among its VPLs, and how many it has
};
inline LayerStratum layerStratum(int i, int count, int layers) {
  LayerStratum s;
  s.layer = std::min(int((int64_t(i) * layers) / count), layers - 1);
  auto firstOf = [&](int l) { return int((int64_t(l) * count + layers - 1) / layers); };
  s.index = i - firstOf(s.layer);
  s.count = firstOf(s.layer + 1) - firstOf(s.layer);
  return s;
}
// The CPU twin of the stratified warp: VPL i of `count`. Unused (a layer of zero weight) gives layer -1.
inline SampledTexel sampleTexelStratified(const std::vector<WeightPyramid>& layers, int i, int count, glm::vec2 shift) {
  const LayerStratum st = layerStratum(i, count, int(layers.size()));
  SampledTexel s;
  const WeightPyramid& p = layers[size_t(st.layer)];
  const double w = p.total();
  if (!(w > 0.0)) return s;
  const glm::vec2 u = shiftedHammersley(uint32_t(st.index), uint32_t(st.count), shift);
  s.layer = st.layer;
  s.texel = warpThroughPyramid(p, u);
  const double wp = p.at(0, s.texel.x, s.texel.y);
  s.fluxScale = wp > 0.0 ? w / (double(st.count) * wp) : 0.0;
  if (!(wp > 0.0)) s.layer = -1;
  return s;
}


// Proportional layer shares (vpl_sample.temporal = coherent, further bounces, N ≥ L): the first L VPLs are one per
// layer (VPL l is point 0 of layer l: the next bounce's source l, so a source never changes); the other N − L are
// shared among the lit layers in proportion to their weights W_l by largest remainders (Hamilton: q_l = (N − L) W_l / W,
// floor(q_l) each, one more for the k largest remainders), so layer l has n_l = 1 + e_l VPLs (0 when W_l = 0) and a
// small change of the weights changes few shares. Within a layer VPL j is point j of one shifted R2 sequence
// (layerSequencePoint: a prefix of the same points whatever n_l), with Φ = Φ_p W_l / (n_l w_p). Computed in float
// in the same order as sample.comp, so the GPU makes the same choices up to rounding (a remainder tie, a quota at an
// integer: GLSL's division and the GPU's float pyramid sums may differ from these in the last bit).
struct LayerShares {
  std::vector<int> count;       // n_l
  std::vector<int> extraFirst;  // where layer l's VPLs 1 … n_l − 1 start among the N − L after the first L
};
inline LayerShares layerShares(const std::vector<float>& weights, int total) {
  const int layers = int(weights.size());
  LayerShares s;
  s.count.assign(size_t(layers), 0);
  s.extraFirst.assign(size_t(layers), 0);
  const int extras = std::max(total - layers, 0);
  float sum = 0.0f;
  for (float w : weights) sum += w;
  std::vector<float> rem(size_t(layers), -1.0f);
  std::vector<int> base(size_t(layers), 0);
  int given = 0;
  for (int l = 0; l < layers; ++l) {
    if (!(weights[size_t(l)] > 0.0f) || !(sum > 0.0f)) continue;
    const float q = float(extras) * weights[size_t(l)] / sum;
    base[size_t(l)] = std::min(int(std::floor(q)), extras);
    rem[size_t(l)] = q - std::floor(q);
    given += base[size_t(l)];
  }
  const int k = extras - given;
  int next = 0;
  for (int l = 0; l < layers; ++l) {
    if (rem[size_t(l)] < 0.0f) continue;
    int rank = 0;
    for (int m = 0; m < layers; ++m)
      rank += rem[size_t(m)] > rem[size_t(l)] || (rem[size_t(m)] == rem[size_t(l)] && m < l) ? 1 : 0;
    int e = base[size_t(l)] + (rank < k ? 1 : 0);
    e = std::min(e, extras - next);  // (float rounding can never hand out more than there are)
    s.count[size_t(l)] = 1 + e;
    s.extraFirst[size_t(l)] = next;
    next += e;
  }
  return s;
}
// Which layer VPL i of N belongs to under these shares, and its place j among the layer's n_l (layer −1: unused).
inline LayerStratum sharedStratum(const LayerShares& s, int i) {
  const int layers = int(s.count.size());
  LayerStratum st;
  st.layer = -1;
  if (i < layers) {
    st.layer = s.count[size_t(i)] > 0 ? i : -1;
    st.index = 0;
    st.count = s.count[size_t(i)];
    return st;
  }
  const int e = i - layers;
  for (int l = 0; l < layers; ++l) {
    if (s.count[size_t(l)] > 1 && e >= s.extraFirst[size_t(l)] && e < s.extraFirst[size_t(l)] + s.count[size_t(l)] - 1) {
      st.layer = l;
      st.index = 1 + e - s.extraFirst[size_t(l)];
      st.count = s.count[size_t(l)];
      break;
    }
  }
  return st;
}
// The next bounce's sources drawn from a shared bounce: source l is layer l's first VPL (slot l), standing for its
// n_l VPLs; an unlit layer's source goes to the layer with the most VPLs per source so far (ties: the lowest), which
// it splits: that layer's next VPL, each of its p sources then standing for n_m / p (unbiased: each is a sample of
// the layer). Unlit and no layer left to split: weight 0. As sample.comp writes them.
struct SharedSource {
  int slot = 0;       // the VPL, counted from the bounce's first
  float scale = 0.0f;  // the VPLs of its layer it stands for
};
inline std::vector<SharedSource> sharedSources(const LayerShares& s) {
  const int layers = int(s.count.size());
  const size_t n = static_cast<size_t>(layers);
  std::vector<int> parts(n, 0), donor(n, -1), part(n, 0);
  for (int l = 0; l < layers; ++l) parts[size_t(l)] = s.count[size_t(l)] > 0 ? 1 : 0;
  for (int u = 0; u < layers; ++u) {
    if (s.count[size_t(u)] > 0) continue;
    int best = -1;
    for (int m = 0; m < layers; ++m) {
      if (parts[size_t(m)] == 0 || parts[size_t(m)] >= s.count[size_t(m)]) continue;
      if (best < 0 || int64_t(s.count[size_t(m)]) * parts[size_t(best)] > int64_t(s.count[size_t(best)]) * parts[size_t(m)])
        best = m;
    }
    if (best < 0) break;
    donor[size_t(u)] = best;
    part[size_t(u)] = parts[size_t(best)]++;
  }
  std::vector<SharedSource> out(n);
  for (int l = 0; l < layers; ++l) {
    SharedSource& e = out[size_t(l)];
    e.slot = l;
    if (s.count[size_t(l)] > 0) {
      e.scale = float(s.count[size_t(l)]) / float(parts[size_t(l)]);
    } else if (donor[size_t(l)] >= 0) {
      const int m = donor[size_t(l)];
      e.slot = layers + s.extraFirst[size_t(m)] + part[size_t(l)] - 1;
      e.scale = float(s.count[size_t(m)]) / float(parts[size_t(m)]);
    }
  }
  return out;
}
// Point j of layer l's sequence: R2 (the plastic number's Kronecker sequence) in 32-bit fixed point, offset per
// layer (golden ratio, √2 − 1) and by the bounce's shift. As sample.comp computes it.
inline glm::vec2 layerSequencePoint(uint32_t j, uint32_t layer, glm::vec2 shift) {
  const uint32_t bx = j * 3242174889u + layer * 2654435769u, by = j * 2447445414u + layer * 1779033704u;
  glm::vec2 u(float(bx >> 8u) * (1.0f / 16777216.0f), float(by >> 8u) * (1.0f / 16777216.0f));
  u += shift;
  return u - glm::floor(u);
}
// The CPU twin of the shared warp: VPL i of `count` (count ≥ layers). Unused gives layer -1.
inline SampledTexel sampleTexelShared(const std::vector<WeightPyramid>& layers, int i, int count, glm::vec2 shift) {
  std::vector<float> weights;
  for (const WeightPyramid& p : layers) weights.push_back(float(p.total()));
  const LayerStratum st = sharedStratum(layerShares(weights, count), i);
  SampledTexel s;
  if (st.layer < 0) return s;
  const WeightPyramid& p = layers[size_t(st.layer)];
  const glm::vec2 u = layerSequencePoint(uint32_t(st.index), uint32_t(st.layer), shift);
  s.layer = st.layer;
  s.texel = warpThroughPyramid(p, u);
  const double wp = p.at(0, s.texel.x, s.texel.y);
  s.fluxScale = wp > 0.0 ? double(weights[size_t(st.layer)]) / (double(st.count) * wp) : 0.0;
  if (!(wp > 0.0)) s.layer = -1;
  return s;
}

}  // namespace ml::manylight
