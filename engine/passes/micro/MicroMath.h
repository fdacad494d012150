#pragma once
// CPU twin of the micro pass's cut traversal (glsl/passes/micro/splat.glsl): what one VPL's paraboloid tile holds
// after splatting the point hierarchy (engine/README.md, Formulas: micro-rendering). For every node, in the VPL's
// frame (z = its normal): a sphere wholly below the VPL's surface (c.z < −r) is skipped with its subtree; an inner
// node whose sphere, at its nearest distance d − r, spans at most `cut` paraboloid texels (2r / footprint; a thick
// node ML_MICRO_THICK_CUT of that) is splatted and its subtree skipped, and so is every leaf reached (each subtree of the frontier is traversed on its
// own: nodes above it are never cut). A splat writes each texel near the node's centre whose centre ray hits it, at
// the hit's distance: a leaf's sub-triangle, a flat node's disc (its radius, in its plane), a thicker node's sphere
// (depth: the ray's closest approach to the centre) — point sampling, as a rasteriser does, so nothing dilates by a
// texel. Centres within ML_MICRO_MIN_ELEVATION of the VPL's plane are not splatted. Each texel keeps the nearest
// depth (distance / far). Single precision, as the shader.
#include <algorithm>
#include <cmath>
#include <functional>
#include <vector>

#include <glm/gtc/packing.hpp>

#include "passes/common/ManyLightMath.h"
#include "passes/ism/IsmMath.h"
#include "passes/micro/PointHierarchy.h"
#include "shared/Ism.h"
#include "shared/Micro.h"

namespace ml::micro {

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
// bounceNodes (shared/Micro.h, packBounceNodes; one per node): flat nodes splatted as their rectangles, as the
// micro-rendered RSMs do (ML_MICRO_NODE_RECTS), and thick ones as their box or sphere, each texel kept with the
// node's coverage by a hash of (node, texel, salt); null: as their discs and spheres, as the micro pass.
inline void splatVpl(const PointHierarchy& h, const glm::vec3& y, const glm::vec3& n, int tile, float far, float cut,
                     std::vector<float>& depth, TraversalStats* stats = nullptr,
                     const glm::uvec4* bounceNodes = nullptr, uint32_t salt = 0) {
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
    // A node in the VPL's own plane: if no point of its slab rises above ML_MICRO_MIN_ELEVATION (a lower bound over
    // its distances), none of its leaves would be splatted: skipped with its subtree (the VPL's own surface, seen
    // edge-on at the rim, would otherwise be refined as finely as anything).
    if (c.z < r && dist > r) {
      const float cosine = std::min(std::abs(f.local(unpackOctahedral(node.normal)).z), 1.0f);
      const float rise = c.z + node.radius * std::sqrt(std::max(0.0f, 1.0f - cosine * cosine)) + node.thickness * cosine;
      if (rise <= float(ML_MICRO_MIN_ELEVATION) * (dist - r)) {
        i = node.skip;
        continue;
      }
    }
    const bool leaf = node.leaf(i);
    bool splat = leaf;
    if (!leaf && dist > r) {
      const float nodeCut = node.thick(i) ? float(ML_MICRO_THICK_CUT) * cut : cut;
      splat = 2.0f * r / footprint(dist - r, paraboloid(c / dist), tile) <= nodeCut;
    }
    if (!splat) {
      ++i;
      continue;
    }
    i = node.skip;
    if (!(c.z > float(ML_MICRO_MIN_ELEVATION) * dist) || !(dist > 0.0f)) continue;
    if (stats) ++(leaf ? stats->leafSplats : stats->innerSplats);
    // The texels whose centre ray may meet the node: its sphere's radius in texels, with a margin for the map's
    // distortion across it.
    const glm::vec2 uvc = paraboloid(c / dist);
    const glm::vec2 fc = (uvc * 0.5f + 0.5f) * float(tile);  // the centre in texels
    const float reach = std::min(r / footprint(dist, uvc, tile) * float(ML_MICRO_WINDOW_MARGIN),
                                 float(ML_MICRO_MAX_SPLAT_RADIUS));
    // Texels q whose centre q + 0.5 lies within reach of fc on both axes.
    const glm::ivec2 lo = glm::max(glm::ivec2(glm::ceil(fc - 0.5f - reach)), glm::ivec2(0));
    const glm::ivec2 hi = glm::min(glm::ivec2(glm::floor(fc - 0.5f + reach)), glm::ivec2(tile - 1));
    glm::vec3 a(0.0f), b(0.0f), cc(0.0f), nl(0.0f);
    if (leaf) {
      const glm::vec4* tri = &h.triangles()[3 * size_t(node.leafIndex)];
      a = f.local(glm::vec3(tri[0]) - y);
      b = f.local(glm::vec3(tri[1]) - y);
      cc = f.local(glm::vec3(tri[2]) - y);
    } else {
      nl = f.local(unpackOctahedral(node.normal));
    }
    glm::vec3 ru(0.0f), rv(0.0f);
    glm::vec2 halfExtent(0.0f);
    if (bounceNodes) {
      ru = f.local(unpackOctahedral(bounceNodes[current].z));
      rv = glm::cross(nl, ru);
      halfExtent = glm::unpackHalf2x16(bounceNodes[current].w);
    }
    // A thick node's box: axis .z, tangent rotated by (.x >> 25) · π/128 (boxFrame).
    glm::vec3 bu(0.0f), bv(0.0f), bw(0.0f);
    if (bounceNodes && node.thick(current)) {
      const glm::vec3 axis = unpackOctahedral(bounceNodes[current].z);
      glm::vec3 tangent, bitangent;
      boxFrame(axis, bounceNodes[current].x >> 25, tangent, bitangent);
      bw = f.local(axis);
      bu = f.local(tangent);
      bv = f.local(bitangent);
    }
    const bool flat = node.thickness <= float(ML_MICRO_FLAT) * r;
    for (int qy = lo.y; qy <= hi.y; ++qy)
      for (int qx = lo.x; qx <= hi.x; ++qx) {
        const glm::ivec2 q(qx, qy);
        const glm::vec2 quv = (glm::vec2(q) + 0.5f) / float(tile) * 2.0f - 1.0f;
        if (glm::dot(quv, quv) > 1.0f) continue;
        const glm::vec3 dir = fromParaboloid(quv);
        float t = -1.0f;
        if (leaf) {
          t = rayTriangle(dir, a, b, cc);
        } else if (flat) {
          // The disc of the node's radius in its plane.
          const float denom = glm::dot(dir, nl);
          if (std::abs(denom) > 1e-6f) {
            t = glm::dot(c, nl) / denom;
            const glm::vec3 p = dir * t - c;
            if (bounceNodes ? std::abs(glm::dot(p, ru)) > halfExtent.x || std::abs(glm::dot(p, rv)) > halfExtent.y
                            : glm::dot(p, p) > r * r)
              t = -1.0f;
          }
        } else if (bounceNodes) {
          const glm::uvec4 extra = bounceNodes[current];
          if ((extra.x & (1u << 24)) != 0u) {
            // The box that holds the node's surfaces (its rectangle, and their slab along the normal): where the
            // ray enters it.
            const glm::vec3 o(-glm::dot(c, bu), -glm::dot(c, bv), -glm::dot(c, bw));
            const glm::vec3 d(glm::dot(dir, bu), glm::dot(dir, bv), glm::dot(dir, bw));
            t = rayBoxEnter(o, d, glm::vec3(halfExtent, glm::unpackHalf2x16(extra.y).x));
          } else {
            const float along = glm::dot(c, dir);
            if (glm::dot(c, c) - along * along <= r * r) t = along;
          }
          // Kept with the probability that a ray through the shape meets the node's surfaces.
          if (t > 0.0f && float(manylight::pcgHash(current ^ manylight::pcgHash(uint32_t(q.x) +
                                                                          manylight::pcgHash(uint32_t(q.y) + salt))) >> 8) *
                                  (1.0f / 16777216.0f) >= glm::unpackHalf2x16(extra.y).y)
            t = -1.0f;
        } else {
          // The sphere, at the ray's closest approach to its centre.
          const float along = glm::dot(c, dir);
          if (glm::dot(c, c) - along * along <= r * r) t = along;
        }
        if (t > 0.0f) write(q, t / far);
      }
    continue;
  }
  }
}

}  // namespace ml::micro
