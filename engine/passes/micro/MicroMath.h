#pragma once
// CPU twin of the micro pass's cut traversal (glsl/passes/micro/splat.comp): what one VPL's paraboloid tile holds
// after splatting the point hierarchy (engine/README.md, Formulas: micro-rendering). For every node, in the VPL's
// frame (z = its normal): a sphere wholly below the VPL's surface (c.z < −r) is skipped with its subtree; an inner
// node whose sphere, at its nearest distance d − r, spans at most `cut` paraboloid texels (2r / footprint) is
// splatted as one point at its centre (depth = centre distance; none when the centre is not above the surface) and
// its subtree skipped (each subtree of the frontier is traversed on its own: nodes above it are never cut); a leaf disc is splatted at its centre texel and at every texel of its tile whose centre ray
// meets the disc (depth = the ray's distance to the disc's plane), within ML_MICRO_MAX_SPLAT_RADIUS texels. Each
// texel keeps the nearest depth (distance / far). Single precision, as the shader.
#include <algorithm>
#include <cmath>
#include <functional>
#include <vector>

#include "passes/ism/IsmMath.h"
#include "passes/micro/PointHierarchy.h"
#include "shared/Ism.h"
#include "shared/Micro.h"

namespace ml::micro {

struct Frame {
  glm::vec3 t, b, n;
  glm::vec3 local(const glm::vec3& v) const { return {glm::dot(v, t), glm::dot(v, b), glm::dot(v, n)}; }
};

// glsl/common/frame.glsl's orthonormalFrame, in float.
inline Frame frameOf(const glm::vec3& n) {
  const float s = n.z >= 0.0f ? 1.0f : -1.0f;
  const float a = -1.0f / (s + n.z);
  const float c = n.x * n.y * a;
  return {glm::vec3(1.0f + s * n.x * n.x * a, s * c, -s * n.x), glm::vec3(c, s + n.y * n.y * a, -n.y), n};
}

inline glm::vec2 paraboloid(const glm::vec3& d) { return glm::vec2(d.x, d.y) / (1.0f + d.z); }
inline glm::vec3 fromParaboloid(const glm::vec2& uv) {
  const float r2 = glm::dot(uv, uv);
  return glm::vec3(2.0f * uv.x, 2.0f * uv.y, 1.0f - r2) / (1.0f + r2);
}
inline float footprint(float dist, const glm::vec2& uv, int tile) {
  return 4.0f * dist / (float(tile) * (1.0f + glm::dot(uv, uv)));
}
inline glm::ivec2 texelOf(const glm::vec3& local, int tile) {
  const glm::vec2 uv = paraboloid(glm::normalize(local));
  return glm::clamp(glm::ivec2(glm::floor((uv * 0.5f + 0.5f) * float(tile))), glm::ivec2(0), glm::ivec2(tile - 1));
}

struct TraversalStats {
  long visited = 0, innerSplats = 0, leafSplats = 0, texelsWritten = 0;
  std::function<void(glm::ivec2 texel, float depth, uint32_t node)> onWrite;  // optional: every write
};

// One VPL (at y, unit normal n) into a tile×tile depth image (row-major, row 0 = texel y 0), initialised to
// ML_ISM_EMPTY_DEPTH by the caller. cut: the largest projected node size splatted as a point (texels).
inline void splatVpl(const PointHierarchy& h, const glm::vec3& y, const glm::vec3& n, int tile, float far, float cut,
                     std::vector<float>& depth, TraversalStats* stats = nullptr) {
  const Frame f = frameOf(n);
  const std::vector<MicroNode>& nodes = h.nodes();
  uint32_t current = 0;
  auto write = [&](glm::ivec2 q, float d) {
    if (stats && stats->onWrite) stats->onWrite(q, d, current);
    float& t = depth[size_t(q.y) * size_t(tile) + size_t(q.x)];
    t = std::min(t, std::min(d, float(ML_ISM_EMPTY_DEPTH)));
    if (stats) ++stats->texelsWritten;
  };
  // As the GPU: each subtree of the frontier on its own (nodes above it are never cut).
  for (const uint32_t root : h.frontier()) {
  uint32_t i = root;
  const uint32_t end = nodes[root].skip;
  while (i < end) {
    const MicroNode& node = nodes[i];
    current = i;
    if (stats) ++stats->visited;
    const glm::vec3 c = f.local(node.center - y);
    const float r = node.radius;
    if (c.z < -r) {
      i = node.skip;
      continue;
    }
    const float dist = glm::length(c);
    if (node.leaf(i)) {
      i = node.skip;
      if (!(c.z > float(ML_MICRO_MIN_ELEVATION) * dist) || !(dist > 0.0f)) continue;
      if (stats) ++stats->leafSplats;
      const glm::ivec2 centre = texelOf(c, tile);
      write(centre, dist / far);
      const glm::vec2 uv = paraboloid(c / dist);
      const float rho = r / footprint(dist, uv, tile);
      if (!(rho > 0.5f)) continue;
      const int e = std::min(int(std::floor(rho + 0.5f)), ML_MICRO_MAX_SPLAT_RADIUS);
      const glm::vec3 nl = f.local(node.normal);
      const float plane = glm::dot(c, nl);
      for (int dy = -e; dy <= e; ++dy)
        for (int dx = -e; dx <= e; ++dx) {
          const glm::ivec2 q = centre + glm::ivec2(dx, dy);
          if ((dx == 0 && dy == 0) || q.x < 0 || q.y < 0 || q.x >= tile || q.y >= tile) continue;
          const glm::vec2 quv = (glm::vec2(q) + 0.5f) / float(tile) * 2.0f - 1.0f;
          if (glm::dot(quv, quv) > 1.0f) continue;
          const glm::vec3 dir = fromParaboloid(quv);
          const float denom = glm::dot(dir, nl);
          if (!(std::abs(denom) > 1e-6f)) continue;
          const float t = plane / denom;
          if (!(t > 0.0f)) continue;
          const glm::vec3 p = dir * t - c;
          if (glm::dot(p, p) > r * r) continue;
          write(q, t / far);
        }
      continue;
    }
    if (dist > r) {
      const glm::vec2 uv = paraboloid(c / dist);
      if (2.0f * r / footprint(dist - r, uv, tile) <= cut) {
        if (c.z > float(ML_MICRO_MIN_ELEVATION) * dist) {
          if (stats) ++stats->innerSplats;
          write(texelOf(c, tile), dist / far);
        }
        i = node.skip;
        continue;
      }
    }
    ++i;
  }
  }
}

}  // namespace ml::micro
