#pragma once
// The CPU twin of vpl_gather's exact per-tile culling (glsl/passes/vpl_gather/cull.comp), for the tests: whether a
// VPL may light some receiver of a tile whose positions lie in a box and whose unit normals lie in a cone. false
// only when the gather would add exactly nothing for every such receiver:
//  - an unused slot (positionBounce.w = 0);
//  - a surface VPL whose hemisphere misses the box: max over the box of n_y · (x − y) <= 0 (cos θ_y <= 0);
//  - no receiver can face the VPL: for a unit normal n within angle α of the axis a, n · w <= cos α (a · w) +
//    sin α |w| (w = y − x, α < 90°), so max over the box of cos α (a · w) + sin α |w| <= 0 means cos θ_x <= 0.
#include <algorithm>
#include <cmath>

#include <glm/glm.hpp>

namespace ml {

inline int cullWords(int slots) { return (std::max(slots, 1) + 31) / 32; }

struct CullTile {
  glm::vec3 lo{0.0f}, hi{0.0f};  // position bounds
  glm::vec3 axis{0.0f, 0.0f, 1.0f};
  float cosAngle = -1.0f;  // cos of the normal cone's half-angle; <= 0: no facing test
};

// y: the VPL's position; n: its normal (surface VPLs); inMedium: a medium VPL (no hemisphere test).
inline bool vplMayLightTile(const CullTile& t, const glm::vec3& y, const glm::vec3& n, bool inMedium, bool used) {
  if (!used) return false;
  const glm::vec3 center = 0.5f * (t.lo + t.hi), half = 0.5f * (t.hi - t.lo);
  if (!inMedium && glm::dot(n, center - y) + glm::dot(glm::abs(n), half) <= 0.0f) return false;
  if (t.cosAngle > 0.0f) {
    const glm::vec3 w = y - center;
    const float facing = glm::dot(t.axis, w) + glm::dot(glm::abs(t.axis), half);
    const float farthest = glm::length(glm::abs(w) + half);
    const float sinA = std::sqrt(std::max(1.0f - t.cosAngle * t.cosAngle, 0.0f));
    if (t.cosAngle * facing + sinA * farthest <= 0.0f) return false;
  }
  return true;
}

}  // namespace ml
