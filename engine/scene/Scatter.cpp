#include "scene/Scatter.h"

#include <cmath>

#include <glm/gtc/matrix_transform.hpp>

#include "scene/Shapes.h"

namespace ml {

namespace {
// PCG hash (Jarzynski & Olano 2020): the same stream on every platform (std distributions are not).
uint32_t hash(uint32_t v) {
  const uint32_t state = v * 747796405u + 2891336453u;
  const uint32_t word = ((state >> ((state >> 28u) + 4u)) ^ state) * 277803737u;
  return (word >> 22u) ^ word;
}
float unit(uint32_t& state) {
  state = hash(state);
  return float(state >> 8) * (1.0f / 16777216.0f);
}
constexpr float kTwoPi = 6.28318530717958647692f;
}  // namespace

size_t scatterTrianglesPerCopy(const ScatterParams& p) {
  if (p.shape == "box") return 12;
  return size_t(20) << (2 * p.subdivisions);
}

Mesh makeScatter(const ScatterParams& p) {
  const Mesh unitShape = p.shape == "box" ? makeBox(glm::vec3(1.0f)) : makeIcosphere(1.0f, p.subdivisions, false);
  Mesh out;
  out.positions.reserve(unitShape.positions.size() * size_t(p.count));
  out.normals.reserve(out.positions.capacity());
  out.indices.reserve(unitShape.indices.size() * size_t(p.count));
  uint32_t state = hash(p.seed ^ 0x5CA77E12u);
  for (int i = 0; i < p.count; ++i) {
    const glm::vec3 u(unit(state), unit(state), unit(state));
    const glm::vec3 centre = p.regionMin + u * (p.regionMax - p.regionMin);
    glm::vec3 size(p.sizeMin + unit(state) * (p.sizeMax - p.sizeMin));
    const float turn = unit(state) * kTwoPi;
    if (p.shape == "box") size = {size.x, p.sizeMin + unit(state) * (p.sizeMax - p.sizeMin), p.sizeMin + unit(state) * (p.sizeMax - p.sizeMin)};
    const glm::mat3 rotate(glm::rotate(glm::mat4(1.0f), turn, glm::vec3(0.0f, 1.0f, 0.0f)));
    const uint32_t base = uint32_t(out.positions.size());
    for (size_t v = 0; v < unitShape.positions.size(); ++v) {
      out.positions.push_back(centre + rotate * (unitShape.positions[v] * size));
      // Inverse transpose of R·S is R·S⁻¹.
      out.normals.push_back(glm::normalize(rotate * (unitShape.normals[v] / size)));
    }
    for (uint32_t idx : unitShape.indices) out.indices.push_back(base + idx);
  }
  out.uvs.assign(out.positions.size(), glm::vec2(0.0f));
  return out;
}

}  // namespace ml
