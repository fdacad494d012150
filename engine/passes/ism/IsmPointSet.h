#pragma once
// The surface point set of the imperfect shadow maps [RGKSDK09]: points spread over all triangles in proportion
// to their area, each stored as (triangle, two barycentric coordinates) so that it follows moving geometry; world
// positions are recomputed from the current vertex positions. The set is cut into slices of `pointsPerSlice`
// points; each slice is on its own a stratified, area-proportional sample of the whole scene, and VPL i renders
// slice i mod slices (disjoint subsets of one large set while VPLs × points per map fit kMaxIsmPoints).
#include <cstdint>
#include <vector>

#include <glm/glm.hpp>

#include "scene/Scene.h"

namespace ml {

// The scene's triangles flattened in GpuScene's order (meshes one after another): triangle t is vertices
// indices[3t..3t+2] of positions.
struct TriangleSoup {
  std::vector<glm::vec3> positions;
  std::vector<uint32_t> indices;
  size_t triangleCount() const { return indices.size() / 3; }
  static TriangleSoup fromScene(const Scene& scene);
};

struct SurfacePoint {
  uint32_t triangle = 0;
  float u = 0.0f, v = 0.0f;  // p = (1 − u − v) a + u b + v c
};

// Most points the set holds (memory: 16 bytes of GPU position and 12 of sample each).
inline constexpr int kMaxIsmPoints = 1 << 23;

class IsmPointSet {
 public:
  // `slices` slices of `pointsPerSlice` points; slice s depends only on (seed, s, pointsPerSlice, triangles).
  static IsmPointSet build(const TriangleSoup& soup, int pointsPerSlice, int slices, uint32_t seed);
  const std::vector<SurfacePoint>& points() const { return mPoints; }
  int pointsPerSlice() const { return mPointsPerSlice; }
  int slices() const { return mSlices; }
  // World positions (w = 1) from the current vertex positions (same triangles, any vertex positions): called
  // when the scene moves.
  std::vector<glm::vec4> worldPositions(const TriangleSoup& soup) const;

 private:
  std::vector<SurfacePoint> mPoints;
  int mPointsPerSlice = 0, mSlices = 0;
};

}  // namespace ml
