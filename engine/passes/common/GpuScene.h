#pragma once
// The scene's triangles, materials and textures on the GPU, shared by every pass that rasterises geometry.
// One interleaved vertex buffer (position, normal, uv) and one index buffer; a draw per mesh.
#include <vector>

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

  // Vertex attribute locations, matched by the geometry shaders.
  static constexpr unsigned kPositionLocation = 0;
  static constexpr unsigned kNormalLocation = 1;
  static constexpr unsigned kUvLocation = 2;

 private:
  gl::Buffer mVertices, mIndices;
  gl::VertexArray mVao;
  std::vector<Draw> mDraws;
  std::vector<Material> mMaterials;
  Aabb mBounds;
  std::vector<gl::Texture> mTextures;
};

}  // namespace ml
