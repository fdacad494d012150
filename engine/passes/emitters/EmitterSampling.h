#pragma once
// Emitter VPLs (engine/README.md, Formulas "Emitters"): emissive triangles of the scene become cosine-emitting VPLs,
// chosen in proportion to their flux π L_e A (luminance), stratified over the triangles with a shifted Hammersley
// set, so a triangle gets N P_t VPLs up to rounding and each carries Φ_i = π L_e A / (N P_t). Emitters are one-sided:
// they emit on the side the triangle's winding faces (the side its vertex normals point to), like Mitsuba's `area`
// emitter, which the references use. Deterministic for a seed. CPU only; EmittersPass uploads the result.
#include <cstdint>
#include <vector>

#include <glm/glm.hpp>

#include "scene/Scene.h"

namespace ml {

// Rec.709 luminance of a linear RGB flux or radiance: the weight emitters are sampled by (and vpl_sample splits the
// first bounce between spot lights and emitters by).
inline double luminance(const glm::dvec3& c) { return 0.2126 * c.x + 0.7152 * c.y + 0.0722 * c.z; }

struct EmitterTriangle {
  glm::vec3 a{0.0f}, b{0.0f}, c{0.0f};
  glm::vec3 normal{0.0f, 0.0f, 1.0f};  // unit, on the emitting side
  glm::vec3 radiance{0.0f};             // L_e (W/(m² sr))
  double area = 0.0;                    // m²
  double power = 0.0;                   // π L_e A in luminance (W): the sampling weight
};

// Every emissive triangle of the scene with area > 0 (a degenerate or zero-radiance triangle sends nothing).
std::vector<EmitterTriangle> collectEmitters(const Scene& scene);

struct EmitterVpl {
  glm::vec3 position{0.0f};
  glm::vec3 normal{0.0f};
  glm::vec3 flux{0.0f};  // Φ_i (W): emits Φ_i cos θ / π
  uint32_t triangle = 0;
};

// Total emitted flux π Σ L_e A (RGB, W): what the emitter VPLs' fluxes add up to.
glm::dvec3 emittedFlux(const std::vector<EmitterTriangle>& emitters);

// `count` emitter VPLs (none when there is no emitter). `seed` rotates the pattern.
std::vector<EmitterVpl> sampleEmitters(const std::vector<EmitterTriangle>& emitters, int count, uint32_t seed);

}  // namespace ml
