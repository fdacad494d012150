#pragma once
// The scene's triangles, materials and textures on the GPU, shared by every pass that rasterises geometry.
// One interleaved vertex buffer (position, normal, uv, mesh) and one index buffer; a draw per mesh. Animated
// meshes are stored in object space and placed by their transform in the instance buffer (common/instances.glsl),
// so an object that moves costs one small buffer update, not a vertex upload.
#include <vector>

#include "gl/Program.h"
#include "gl/Resources.h"
#include "scene/Scene.h"

namespace ml {

class GpuScene {
 public:
  explicit GpuScene(const Scene& scene);

  struct Draw {
    int firstIndex = 0;
    int indexCount = 0;
    int material = 0;
  };
  const gl::VertexArray& vertexArray() const { return mVao; }
  const std::vector<Draw>& draws() const { return mDraws; }
  // The material's albedo texture, or null if it has none.
  const gl::Texture* albedoTexture(int material) const;
  const Material& material(int index) const { return mMaterials[size_t(index)]; }
  const Aabb& bounds() const { return mBounds; }
  // Longest distance between two points of the scene (m): the far range of VPL depth maps.
  float diameter() const { return mBounds.empty() ? 1.0f : 2.0f * mBounds.radius(); }
  size_t triangleCount() const { return mTriangleCount; }

  // Draws every mesh with `program` bound, setting the material uniforms the scene shaders declare
  // (uAlbedo, uHasAlbedoTexture, and uEmission where the program declares it) and binding the albedo texture to ML_UNIT_ALBEDO_TEXTURE.
  void drawWithMaterials(gl::Program& program) const;
  // Draws every mesh `instances` times (no material uniforms).
  void drawInstanced(int instances) const;
  // Draws every mesh once (no material uniforms).
  void drawGeometry() const;
  // The animated objects' current transforms (Scene posed by poseScene) into the instance buffer.
  void updateInstances(const Scene& scene);
  // As drawWithMaterials, but from a copy of the meshes whose triangles are split until no edge is longer than
  // 1/kFineEdgesPerDiameter of the scene: for non-linear projections (paraboloid maps), where a long edge's
  // straight image on the map departs from its true, curved one.
  void drawFineWithMaterials(gl::Program& program) const;
  size_t fineTriangleCount() const { return mFineTriangleCount; }
  static constexpr int kFineEdgesPerDiameter = 48;
  static constexpr int kFineMaxSplit = 32;  // at most 32² pieces per triangle

  // Vertex attribute locations, matched by the geometry shaders.
  static constexpr unsigned kPositionLocation = 0;
  static constexpr unsigned kNormalLocation = 1;
  static constexpr unsigned kUvLocation = 2;
  static constexpr unsigned kInstanceLocation = 3;  // uint: the mesh, index into the instance buffer

 private:
  void drawWithMaterials(const gl::VertexArray& vao, const std::vector<Draw>& draws, gl::Program& program) const;

  void bindInstances() const;

  gl::Buffer mVertices, mIndices, mInstances;
  gl::VertexArray mVao;
  std::vector<Draw> mDraws;
  std::vector<Material> mMaterials;
  Aabb mBounds;
  size_t mTriangleCount = 0;
  gl::Buffer mFineVertices, mFineIndices;
  gl::VertexArray mFineVao;
  std::vector<Draw> mFineDraws;
  size_t mFineTriangleCount = 0;
  std::vector<gl::Texture> mTextures;
};

}  // namespace ml
