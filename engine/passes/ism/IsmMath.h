#pragma once
// CPU twins of the ism pass's shaders (glsl/common/ism.glsl, glsl/passes/ism/*): the atlas layout, the
// paraboloid projection of a point into its VPL's tile, the splat (nearest point per texel), pull-push with depth
// intervals, and the gather's lookup footprint. Unit tests check these against closed forms and synthetic
// images; the GPU tests check the shaders against these.
#include <algorithm>
#include <cmath>
#include <optional>
#include <vector>

#include <glm/glm.hpp>

#include "passes/common/ManyLightMath.h"
#include "shared/Ism.h"

namespace ml::ism {

// Tiles of `tile` texels a side, `columns` per row, row-major; VPL i has tile i.
struct AtlasLayout {
  int tile = 0;
  int columns = 0, rows = 0;
  int width() const { return columns * tile; }
  int height() const { return rows * tile; }
  glm::ivec2 origin(int vpl) const { return {vpl % columns * tile, vpl / columns * tile}; }
};
// As square as fits under maxSize texels a side; nullopt when it cannot fit.
inline std::optional<AtlasLayout> atlasLayout(int vpls, int tile, int maxSize) {
  AtlasLayout l;
  l.tile = tile;
  const int n = std::max(1, vpls);
  l.columns = std::max(1, std::min(maxSize / tile, int(std::ceil(std::sqrt(double(n))))));
  l.rows = (n + l.columns - 1) / l.columns;
  if (l.columns * tile > maxSize || l.rows * tile > maxSize) return std::nullopt;
  return l;
}
inline bool isPowerOfTwo(int v) { return v > 0 && (v & (v - 1)) == 0; }
// Pyramid levels of a tile: level l has tile >> l texels a side, down to 1.
inline int pyramidLevels(int tile) {
  int levels = 1;
  while ((1 << (levels - 1)) < tile) ++levels;
  return levels;
}

// ---- projection ------------------------------------------------------------------------------------------

struct Splat {
  glm::ivec2 texel{0};  // in the tile, [0, tile)²
  double depth = 0.0;   // distance / far
};
// Point p seen from a VPL at y with unit normal n: nothing for points below the VPL's surface (local z < 0) or on
// it; otherwise the paraboloid texel uv = d.xy / (1 + d.z) -> ((uv + 1) / 2) · tile, and distance / far.
inline std::optional<Splat> projectPoint(const glm::dvec3& p, const glm::dvec3& y, const glm::dvec3& n, int tile,
                                         double far) {
  glm::dvec3 t, b;
  manylight::orthonormalFrame(n, t, b);
  const glm::dvec3 v = p - y;
  const glm::dvec3 local(glm::dot(v, t), glm::dot(v, b), glm::dot(v, n));
  const double dist = glm::length(local);
  if (!(local.z >= 0.0) || !(dist > 0.0)) return std::nullopt;
  const glm::dvec2 uv = manylight::paraboloidFromDirection(local / dist);
  const glm::dvec2 f = (uv * 0.5 + 0.5) * double(tile);
  Splat s;
  s.texel = glm::clamp(glm::ivec2(glm::floor(f)), glm::ivec2(0), glm::ivec2(tile - 1));
  s.depth = std::min(dist / far, double(ML_ISM_EMPTY_DEPTH));
  return s;
}

// World size of one paraboloid texel at distance `dist` in direction uv: the map's angular density is
// dθ = 2 du / (1 + |uv|²) and a texel spans du = 2 / tile, so the footprint is 4 · dist / (tile (1 + |uv|²)) m.
inline double texelFootprint(double dist, const glm::dvec2& uv, int tile) {
  return 4.0 * dist / (double(tile) * (1.0 + glm::dot(uv, uv)));
}

// ---- depth images (pull-push) ------------------------------------------------------------------------------

// One level of a depth image: depth (distance / far) and weight (level-0 samples it stands for; 0 = hole).
struct DepthImage {
  int width = 0, height = 0;
  std::vector<float> depth, weight;
  DepthImage() = default;
  DepthImage(int w, int h) : width(w), height(h), depth(size_t(w) * h, float(ML_ISM_EMPTY_DEPTH)), weight(size_t(w) * h, 0.0f) {}
  size_t index(int x, int y) const { return size_t(y) * width + x; }
};

// Nearest-surface average: the values within ML_ISM_DEPTH_INTERVAL (relative) of the smallest valid one, weighted.
// Returns {depth, weight}; weight 0 when no value is valid.
inline glm::vec2 nearestClusterAverage(const float* depth, const float* weight, int n) {
  float nearest = 1e30f;
  for (int k = 0; k < n; ++k)
    if (weight[k] > 0.0f) nearest = std::min(nearest, depth[k]);
  if (nearest == 1e30f) return {float(ML_ISM_EMPTY_DEPTH), 0.0f};
  const float limit = nearest * float(1.0 + ML_ISM_DEPTH_INTERVAL);
  float sum = 0.0f, w = 0.0f;
  for (int k = 0; k < n; ++k)
    if (weight[k] > 0.0f && depth[k] <= limit) {
      sum += depth[k] * weight[k];
      w += weight[k];
    }
  return {sum / w, w};
}

// Pull: level l+1 from level l, each texel from its 2×2 children. Tiles are a power of two wide, so the children
// of a texel always lie in its own tile.
inline DepthImage pull(const DepthImage& fine) {
  DepthImage coarse(fine.width / 2, fine.height / 2);
  for (int y = 0; y < coarse.height; ++y)
    for (int x = 0; x < coarse.width; ++x) {
      float d[4], w[4];
      for (int k = 0; k < 4; ++k) {
        const size_t i = fine.index(2 * x + (k & 1), 2 * y + (k >> 1));
        d[k] = fine.depth[i];
        w[k] = fine.weight[i];
      }
      const glm::vec2 r = nearestClusterAverage(d, w, 4);
      coarse.depth[coarse.index(x, y)] = r.x;
      coarse.weight[coarse.index(x, y)] = r.y;
    }
  return coarse;
}

// The largest footprint among the values nearestClusterAverage() averages.
inline float clusterFootprint(const float* depth, const float* weight, const float* footprint, int n) {
  float nearest = 1e30f;
  for (int k = 0; k < n; ++k)
    if (weight[k] > 0.0f) nearest = std::min(nearest, depth[k]);
  const float limit = nearest * float(1.0 + ML_ISM_DEPTH_INTERVAL);
  float f = 0.0f;
  for (int k = 0; k < n; ++k)
    if (weight[k] > 0.0f && depth[k] <= limit) f = std::max(f, footprint[k]);
  return f;
}

// Push: level l from its pulled values and the filled level l+1. A valid texel keeps its value; a hole takes the
// bilinear interpolation of the four nearest coarser texels of its own tile (clamped at the tile's border),
// among those within the depth interval of the nearest of them. `tile` is the tile size at level l. The filled
// level's weight is the value's footprint in texels of level l: 1 where valid, twice the largest footprint of the
// coarse texels used in a hole (0: empty); the lookup scales its depth bias by it.
inline DepthImage push(const DepthImage& pulled, const DepthImage& coarseFilled, int tile) {
  DepthImage out = pulled;
  for (float& w : out.weight) w = w > 0.0f ? 1.0f : 0.0f;
  const int coarseTile = std::max(1, tile / 2);
  for (int y = 0; y < out.height; ++y)
    for (int x = 0; x < out.width; ++x) {
      const size_t i = out.index(x, y);
      if (pulled.weight[i] > 0.0f) continue;
      const glm::ivec2 tileIndex(x / tile, y / tile);
      const glm::ivec2 coarseOrigin = tileIndex * coarseTile;
      // Fine texel centre in the coarse tile's texel coordinates.
      const glm::vec2 c = (glm::vec2(x % tile, y % tile) + 0.5f) * 0.5f - 0.5f;
      const glm::ivec2 base(glm::floor(c));
      const glm::vec2 f = c - glm::vec2(base);
      float d[4], w[4], footprint[4];
      for (int k = 0; k < 4; ++k) {
        const glm::ivec2 o(k & 1, k >> 1);
        const glm::ivec2 t = glm::clamp(base + o, glm::ivec2(0), glm::ivec2(coarseTile - 1));
        const size_t j = coarseFilled.index(coarseOrigin.x + t.x, coarseOrigin.y + t.y);
        const float bilinear = (o.x == 1 ? f.x : 1.0f - f.x) * (o.y == 1 ? f.y : 1.0f - f.y);
        d[k] = coarseFilled.depth[j];
        w[k] = coarseFilled.weight[j] > 0.0f ? bilinear : 0.0f;
        footprint[k] = coarseFilled.weight[j];
      }
      const glm::vec2 r = nearestClusterAverage(d, w, 4);
      out.depth[i] = r.x;
      out.weight[i] = r.y > 0.0f ? 2.0f * clusterFootprint(d, w, footprint, 4) : 0.0f;
    }
  return out;
}

// The whole pull-push on an atlas of `tile`-wide tiles: the filled level 0 (weight 0 only where a whole tile is
// empty; those texels hold ML_ISM_EMPTY_DEPTH).
inline DepthImage pullPush(const DepthImage& level0, int tile) {
  std::vector<DepthImage> pulled = {level0};
  for (int t = tile; t > 1; t /= 2) pulled.push_back(pull(pulled.back()));
  DepthImage filled = pulled.back();
  for (int l = int(pulled.size()) - 2; l >= 0; --l) filled = push(pulled[size_t(l)], filled, tile >> l);
  for (size_t i = 0; i < filled.depth.size(); ++i)
    if (!(filled.weight[i] > 0.0f)) filled.depth[i] = float(ML_ISM_EMPTY_DEPTH);
  return filled;
}

}  // namespace ml::ism
