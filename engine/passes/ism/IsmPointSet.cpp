#include "passes/ism/IsmPointSet.h"

#include <algorithm>
#include <cmath>

#include "passes/common/ManyLightMath.h"

namespace ml {

TriangleSoup TriangleSoup::fromScene(const Scene& scene) {
  TriangleSoup s;
  for (const Mesh& mesh : scene.meshes) {
    const uint32_t base = uint32_t(s.positions.size());
    s.positions.insert(s.positions.end(), mesh.positions.begin(), mesh.positions.end());
    for (uint32_t i : mesh.indices) s.indices.push_back(base + i);
  }
  return s;
}

IsmPointSet IsmPointSet::build(const TriangleSoup& soup, int pointsPerSlice, int slices, uint32_t seed) {
  IsmPointSet set;
  set.mPointsPerSlice = pointsPerSlice;
  set.mSlices = slices;
  const size_t triangles = soup.triangleCount();
  if (triangles == 0 || pointsPerSlice <= 0 || slices <= 0) {
    set.mSlices = 0;
    return set;
  }
  // Cumulative area (double: 500k triangles of very different sizes).
  std::vector<double> cdf(triangles + 1, 0.0);
  for (size_t t = 0; t < triangles; ++t) {
    const glm::dvec3 a(soup.positions[soup.indices[3 * t]]), b(soup.positions[soup.indices[3 * t + 1]]),
        c(soup.positions[soup.indices[3 * t + 2]]);
    cdf[t + 1] = cdf[t] + 0.5 * glm::length(glm::cross(b - a, c - a));
  }
  const double total = cdf.back();
  set.mPoints.resize(size_t(pointsPerSlice) * size_t(slices));
  for (int s = 0; s < slices; ++s) {
    const uint32_t sliceHash = manylight::pcgHash(seed * 0x9E3779B9u + uint32_t(s) * 0x85EBCA6Bu + 0x632BE5ABu);
    for (int j = 0; j < pointsPerSlice; ++j) {
      const uint32_t h = manylight::pcgHash(sliceHash + uint32_t(j));
      // Stratum j of the slice along the cumulative area (1D stratified), jittered.
      const double x = (double(j) + double(manylight::unitFloat(h))) / double(pointsPerSlice) * total;
      size_t t = size_t(std::upper_bound(cdf.begin() + 1, cdf.end(), x) - (cdf.begin() + 1));
      t = std::min(t, triangles - 1);
      while (t + 1 < triangles && !(cdf[t + 1] > cdf[t])) ++t;  // never a zero-area triangle
      const double area = cdf[t + 1] - cdf[t];
      // Where x fell in the triangle's interval (stratified too) and a second random number: uniform over the
      // triangle by the square-root warp.
      const double r1 = area > 0.0 ? std::clamp((x - cdf[t]) / area, 0.0, 1.0) : 0.5;
      const double r2 = double(manylight::unitFloat(manylight::pcgHash(h ^ 0xB5297A4Du)));
      const double sq = std::sqrt(r1);
      SurfacePoint& p = set.mPoints[size_t(s) * size_t(pointsPerSlice) + size_t(j)];
      p.triangle = uint32_t(t);
      p.u = float(sq * (1.0 - r2));
      p.v = float(sq * r2);
    }
  }
  return set;
}

std::vector<glm::vec4> IsmPointSet::worldPositions(const TriangleSoup& soup) const {
  std::vector<glm::vec4> out(mPoints.size());
  for (size_t i = 0; i < mPoints.size(); ++i) {
    const SurfacePoint& p = mPoints[i];
    const glm::vec3 a = soup.positions[soup.indices[3 * size_t(p.triangle)]];
    const glm::vec3 b = soup.positions[soup.indices[3 * size_t(p.triangle) + 1]];
    const glm::vec3 c = soup.positions[soup.indices[3 * size_t(p.triangle) + 2]];
    out[i] = glm::vec4((1.0f - p.u - p.v) * a + p.u * b + p.v * c, 1.0f);
  }
  return out;
}

}  // namespace ml
