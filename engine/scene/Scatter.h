#pragma once
// The `scatter` object type: many small copies of a shape (icospheres or boxes) at deterministic random
// positions, sizes and turns inside a region, as one mesh. Procedural clutter that makes visibility expensive
// (hundreds of thousands of triangles, many small occluders) yet loads in well under a second.
#include <cstdint>
#include <string>

#include <glm/glm.hpp>

#include "scene/Scene.h"

namespace ml {

struct ScatterParams {
  std::string shape = "sphere";  // "sphere" | "box"
  int count = 1;
  glm::vec3 regionMin{0.0f}, regionMax{1.0f};  // centres lie in this box (m, local frame)
  float sizeMin = 0.05f, sizeMax = 0.1f;       // sphere radius, or box edge length (m)
  int subdivisions = 2;                        // icosphere levels (spheres only)
  uint32_t seed = 1;
};

// Triangles one copy of the shape has.
size_t scatterTrianglesPerCopy(const ScatterParams& p);
// The copies, in the scatter's local frame (the object's transform is applied afterwards, like any object).
// Boxes get a random turn about the vertical (y) axis and non-uniform edges within [sizeMin, sizeMax].
Mesh makeScatter(const ScatterParams& p);

}  // namespace ml
