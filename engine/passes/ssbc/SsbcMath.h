#pragma once
// The CPU twin of ssbc's node bound (glsl/passes/ssbc/ssbc.glsl, residualNodeBound), for the tests: an upper bound
// of the geometry term cos θ_x cos θ_y / d² between a receiver (x, unit nx) and every point of a pyramid node whose
// points lie in the sphere (c, r) and whose unit normals lie within `spread` (rad) of the unit `mean`. With
// β = asin(r / |c − x|): θ_x >= angle(nx, w) − β, θ_y >= angle(mean, −w) − spread − β, d >= |c − x| − r (the cosines
// by the angle-difference identities). When it is <= b, max(G − b, 0) vanishes on the whole node and the
// hierarchical integrator skips it (ssbc.cull).
#include <algorithm>
#include <cmath>

#include <glm/glm.hpp>

namespace ml {

constexpr float kSsbcCullMargin = 1e-3f;  // added to each cosine bound, against rounding (ML_SSBC_CULL_MARGIN)

inline float residualNodeBound(const glm::vec3& x, const glm::vec3& nx, const glm::vec3& c, float r,
                               const glm::vec3& mean, float spread) {
  const glm::vec3 d = c - x;
  const float dist = glm::length(d);
  if (!(dist > r * 1.001f + 1e-6f) || !(glm::dot(mean, mean) > 0.5f) || !(spread >= 0.0f)) return 1e30f;
  const glm::vec3 w = d / dist;
  const float sb = r / dist, cb = std::sqrt(std::max(1.0f - sb * sb, 0.0f));
  // cos θ_x <= cos(max(α − β, 0)), cos α = nx · w: 1 when α <= β.
  const float ca = glm::dot(nx, w), sa = std::sqrt(std::max(1.0f - ca * ca, 0.0f));
  float cx = ca >= cb ? 1.0f : ca * cb + sa * sb;
  // cos θ_y <= cos(max(α' − γ, 0)), cos α' = −mean · w, γ = β + spread: 1 when α' <= γ (always when γ >= π).
  const float cs = std::cos(spread), ss = std::sin(spread);
  const float cg = cb * cs - sb * ss, sg = sb * cs + cb * ss;
  const float cay = -glm::dot(mean, w), say = std::sqrt(std::max(1.0f - cay * cay, 0.0f));
  float cy = (sg < 0.0f || spread >= 3.1415926f || cay >= cg) ? 1.0f : cay * cg + say * sg;
  cx = std::min(std::max(cx, 0.0f) + kSsbcCullMargin, 1.0f);
  cy = std::min(std::max(cy, 0.0f) + kSsbcCullMargin, 1.0f);
  const float near = dist - r;
  return 1.001f * cx * cy / (near * near);
}

}  // namespace ml
