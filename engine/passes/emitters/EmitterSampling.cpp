#include "passes/emitters/EmitterSampling.h"

#include <algorithm>
#include <cmath>

#include "passes/common/ManyLightMath.h"

namespace ml {

namespace {
constexpr double kPi = 3.14159265358979323846;
}  // namespace

std::vector<EmitterTriangle> collectEmitters(const Scene& scene) {
  std::vector<EmitterTriangle> out;
  for (const Mesh& mesh : scene.meshes) {
    if (mesh.material < 0 || size_t(mesh.material) >= scene.materials.size()) continue;
    const glm::vec3 le = scene.materials[size_t(mesh.material)].emission;
    const double weight = luminance(glm::dvec3(le));
    if (!(weight > 0.0)) continue;
    for (size_t t = 0; t + 2 < mesh.indices.size(); t += 3) {
      const uint32_t i0 = mesh.indices[t], i1 = mesh.indices[t + 1], i2 = mesh.indices[t + 2];
      EmitterTriangle e;
      e.a = mesh.positions[i0];
      e.b = mesh.positions[i1];
      e.c = mesh.positions[i2];
      const glm::dvec3 cr = glm::cross(glm::dvec3(e.b) - glm::dvec3(e.a), glm::dvec3(e.c) - glm::dvec3(e.a));
      const double len = glm::length(cr);
      e.area = 0.5 * len;
      if (!(e.area > 0.0) || !std::isfinite(e.area)) continue;
      glm::dvec3 n = cr / len;
      // The emitting side is the one the winding faces; vertex normals that disagree with it (mirrored
      // transforms, hand-made meshes) decide instead, as they decide the shading side.
      if (mesh.normals.size() == mesh.positions.size()) {
        const glm::dvec3 vn = glm::dvec3(mesh.normals[i0]) + glm::dvec3(mesh.normals[i1]) + glm::dvec3(mesh.normals[i2]);
        if (glm::dot(vn, n) < 0.0) n = -n;
      }
      e.normal = glm::vec3(n);
      e.radiance = le;
      e.power = kPi * weight * e.area;
      out.push_back(e);
    }
  }
  return out;
}

glm::dvec3 emittedFlux(const std::vector<EmitterTriangle>& emitters) {
  glm::dvec3 sum(0.0);
  for (const EmitterTriangle& e : emitters) sum += kPi * glm::dvec3(e.radiance) * e.area;
  return sum;
}

std::vector<EmitterVpl> sampleEmitters(const std::vector<EmitterTriangle>& emitters, int count, uint32_t seed) {
  std::vector<EmitterVpl> out;
  if (emitters.empty() || count <= 0) return out;
  std::vector<double> cdf(emitters.size() + 1, 0.0);
  for (size_t t = 0; t < emitters.size(); ++t) cdf[t + 1] = cdf[t] + emitters[t].power;
  const double total = cdf.back();
  if (!(total > 0.0) || !std::isfinite(total)) return out;
  const uint32_t h = manylight::pcgHash(seed * 2654435761u + 0xE3177E25u);
  const glm::vec2 shift(manylight::unitFloat(manylight::pcgHash(h)), manylight::unitFloat(manylight::pcgHash(h + 1u)));
  out.reserve(size_t(count));
  for (int i = 0; i < count; ++i) {
    const glm::vec2 u = manylight::shiftedHammersley(uint32_t(i), uint32_t(count), shift);
    // Triangle by the first coordinate (stratified: consecutive strata walk the CDF), the remainder of that
    // coordinate and the second one place the point in it.
    const double x = double(u.x) * total;
    size_t t = size_t(std::upper_bound(cdf.begin(), cdf.end(), x) - cdf.begin());
    t = std::clamp<size_t>(t, 1, emitters.size()) - 1;
    while (t + 1 < emitters.size() && !(emitters[t].power > 0.0)) ++t;
    const EmitterTriangle& e = emitters[t];
    const double width = cdf[t + 1] - cdf[t];
    const double u1 = std::clamp(width > 0.0 ? (x - cdf[t]) / width : 0.5, 0.0, 1.0);
    const double u2 = double(u.y);
    // Uniform point on the triangle: (1 − √u1, √u1 (1 − u2), √u1 u2).
    const double s = std::sqrt(u1);
    const glm::dvec3 p = (1.0 - s) * glm::dvec3(e.a) + s * (1.0 - u2) * glm::dvec3(e.b) + s * u2 * glm::dvec3(e.c);
    const double probability = e.power / total;  // P_t; the point is uniform over the triangle's area
    EmitterVpl v;
    v.position = glm::vec3(p);
    v.normal = e.normal;
    v.flux = glm::vec3(kPi * glm::dvec3(e.radiance) * e.area / (double(count) * probability));
    v.triangle = uint32_t(t);
    out.push_back(v);
  }
  return out;
}

}  // namespace ml
