#include "passes/common/GpuScene.h"

#include "gl/State.h"
#include "shared/Bindings.h"

namespace ml {

namespace {
struct Vertex {
  float position[3];
  float normal[3];
  float uv[2];
};
static_assert(sizeof(Vertex) == 32, "interleaved vertex layout");
}  // namespace

GpuScene::GpuScene(const Scene& scene) : mMaterials(scene.materials), mBounds(scene.bounds()) {
  std::vector<Vertex> vertices;
  std::vector<uint32_t> indices;
  for (const Mesh& mesh : scene.meshes) {
    const uint32_t base = uint32_t(vertices.size());
    for (size_t i = 0; i < mesh.positions.size(); ++i) {
      const glm::vec3& p = mesh.positions[i];
      const glm::vec3& n = mesh.normals[i];
      const glm::vec2 uv = i < mesh.uvs.size() ? mesh.uvs[i] : glm::vec2(0.0f);
      vertices.push_back({{p.x, p.y, p.z}, {n.x, n.y, n.z}, {uv.x, uv.y}});
    }
    Draw d;
    d.firstIndex = int(indices.size());
    d.indexCount = int(mesh.indices.size());
    d.material = mesh.material;
    for (uint32_t idx : mesh.indices) indices.push_back(base + idx);
    if (d.indexCount > 0) mDraws.push_back(d);
  }
  mTriangleCount = indices.size() / 3;
  mVertices = gl::Buffer(vertices.size() * sizeof(Vertex), vertices.data(), "scene vertices");
  mIndices = gl::Buffer(indices.size() * sizeof(uint32_t), indices.data(), "scene indices");
  mVao = gl::VertexArray("scene");
  mVao.attribute(kPositionLocation, mVertices, 3, sizeof(Vertex), offsetof(Vertex, position));
  mVao.attribute(kNormalLocation, mVertices, 3, sizeof(Vertex), offsetof(Vertex, normal));
  mVao.attribute(kUvLocation, mVertices, 2, sizeof(Vertex), offsetof(Vertex, uv));
  mVao.indices(mIndices);

  for (const Texture& t : scene.textures) {
    gl::Texture tex(t.srgb ? gl::Format::SRGB8_A8 : gl::Format::RGBA8, t.width, t.height, 0, gl::Filter::Linear,
                    t.name);
    // Scene textures are stored top row first; GL's t=0 is the bottom row, and glTF's uv v=0 is the top.
    // Uploading top-first and sampling at (u, v) therefore matches glTF without a flip.
    tex.uploadBytes(t.rgba8.data());
    mTextures.push_back(std::move(tex));
  }
}

void GpuScene::drawWithMaterials(gl::Program& program) const {
  for (const Draw& draw : mDraws) {
    const Material& m = mMaterials[size_t(draw.material)];
    program.set("uAlbedo", m.albedo);
    program.set("uEmission", m.emission);
    const gl::Texture* tex = albedoTexture(draw.material);
    program.set("uHasAlbedoTexture", tex ? 1 : 0);
    if (tex) tex->bind(ML_UNIT_ALBEDO_TEXTURE);
    gl::drawTriangles(mVao, draw.indexCount, size_t(draw.firstIndex));
  }
}

void GpuScene::drawInstanced(int instances) const {
  for (const Draw& draw : mDraws) gl::drawTrianglesInstanced(mVao, draw.indexCount, size_t(draw.firstIndex), instances);
}

const gl::Texture* GpuScene::albedoTexture(int material) const {
  const int t = mMaterials[size_t(material)].albedoTexture;
  return t >= 0 && size_t(t) < mTextures.size() ? &mTextures[size_t(t)] : nullptr;
}

}  // namespace ml
