#include "passes/common/GpuScene.h"

#include <algorithm>
#include <cmath>

#include "gl/State.h"
#include "shared/Bindings.h"

namespace ml {

namespace {
struct Vertex {
  float position[3];
  float normal[3];
  float uv[2];
  uint32_t instance;  // the mesh: its transform in the instance buffer
};
static_assert(sizeof(Vertex) == 36, "interleaved vertex layout");

// Per mesh (std430): object -> world and the normals' matrix (its cofactor, as a mat4), and whether to apply
// them (static meshes are baked in world space and drawn as they are, bit for bit).
struct InstanceGpu {
  glm::mat4 objectToWorld{1.0f};
  glm::mat4 normalToWorld{1.0f};
  glm::ivec4 flags{0};  // x: 1 = transform the vertices
};
static_assert(sizeof(InstanceGpu) == 144, "std430 layout of InstanceGpu (common/instances.glsl)");

// An animated mesh's vertices are uploaded in object space; its instance transform places them.
Vertex vertexOf(const Mesh& mesh, uint32_t i, uint32_t instance) {
  const bool objectSpace = !mesh.objectPositions.empty();
  const glm::vec3& p = objectSpace ? mesh.objectPositions[i] : mesh.positions[i];
  const glm::vec3& n = objectSpace ? mesh.objectNormals[i] : mesh.normals[i];
  const glm::vec2 uv = i < mesh.uvs.size() ? mesh.uvs[i] : glm::vec2(0.0f);
  return {{p.x, p.y, p.z}, {n.x, n.y, n.z}, {uv.x, uv.y}, instance};
}

std::vector<InstanceGpu> instancesOf(const Scene& scene) {
  std::vector<InstanceGpu> out(std::max<size_t>(1, scene.meshes.size()));
  for (size_t k = 0; k < scene.meshes.size(); ++k) {
    const Mesh& mesh = scene.meshes[k];
    if (mesh.objectPositions.empty() || mesh.object < 0) continue;
    const glm::mat4& m = scene.objects[size_t(mesh.object)].current;
    const glm::mat3 a(m);
    const glm::mat3 cofactor(glm::cross(a[1], a[2]), glm::cross(a[2], a[0]), glm::cross(a[0], a[1]));
    out[k].objectToWorld = m;
    out[k].normalToWorld = glm::mat4(cofactor);
    out[k].flags.x = 1;
  }
  return out;
}

Vertex lerp3(const Vertex& a, const Vertex& b, const Vertex& c, float u, float v) {
  const float w = 1.0f - u - v;
  Vertex r{};
  for (int k = 0; k < 3; ++k) {
    r.position[k] = w * a.position[k] + u * b.position[k] + v * c.position[k];
    r.normal[k] = w * a.normal[k] + u * b.normal[k] + v * c.normal[k];
  }
  for (int k = 0; k < 2; ++k) r.uv[k] = w * a.uv[k] + u * b.uv[k] + v * c.uv[k];
  r.instance = a.instance;
  return r;
}

// Splits a triangle into n² congruent pieces over a barycentric grid.
void appendSplit(const Vertex& a, const Vertex& b, const Vertex& c, int n, std::vector<Vertex>& vertices,
                 std::vector<uint32_t>& indices) {
  const uint32_t base = uint32_t(vertices.size());
  auto index = [&](int i, int j) {  // row i (0..n), column j (0..n-i)
    return base + uint32_t(i * (n + 1) - i * (i - 1) / 2 + j);
  };
  for (int i = 0; i <= n; ++i)
    for (int j = 0; j <= n - i; ++j) vertices.push_back(lerp3(a, b, c, float(j) / n, float(i) / n));
  for (int i = 0; i < n; ++i)
    for (int j = 0; j < n - i; ++j) {
      indices.insert(indices.end(), {index(i, j), index(i, j + 1), index(i + 1, j)});
      if (j + 1 < n - i) indices.insert(indices.end(), {index(i, j + 1), index(i + 1, j + 1), index(i + 1, j)});
    }
}
// The interleaved layout the scene shaders read (GpuScene::k*Location).
gl::VertexArray vertexArrayOf(const gl::Buffer& vertices, const gl::Buffer& indices, const std::string& label) {
  gl::VertexArray vao(label);
  vao.attribute(GpuScene::kPositionLocation, vertices, 3, sizeof(Vertex), offsetof(Vertex, position));
  vao.attribute(GpuScene::kNormalLocation, vertices, 3, sizeof(Vertex), offsetof(Vertex, normal));
  vao.attribute(GpuScene::kUvLocation, vertices, 2, sizeof(Vertex), offsetof(Vertex, uv));
  vao.attributeUint(GpuScene::kInstanceLocation, vertices, sizeof(Vertex), offsetof(Vertex, instance));
  vao.indices(indices);
  return vao;
}
}  // namespace

GpuScene::GpuScene(const Scene& scene) : mMaterials(scene.materials), mBounds(scene.bounds()) {
  std::vector<Vertex> vertices;
  std::vector<uint32_t> indices;
  for (size_t k = 0; k < scene.meshes.size(); ++k) {
    const Mesh& mesh = scene.meshes[k];
    const uint32_t base = uint32_t(vertices.size());
    for (size_t i = 0; i < mesh.positions.size(); ++i) vertices.push_back(vertexOf(mesh, uint32_t(i), uint32_t(k)));
    Draw d;
    d.firstIndex = int(indices.size());
    d.indexCount = int(mesh.indices.size());
    d.material = mesh.material;
    for (uint32_t idx : mesh.indices) indices.push_back(base + idx);
    if (d.indexCount > 0) mDraws.push_back(d);
  }
  mTriangleCount = indices.size() / 3;

  {
    const float maxEdge = (mBounds.empty() ? 1.0f : 2.0f * mBounds.radius()) / float(kFineEdgesPerDiameter);
    std::vector<Vertex> fineVertices;
    std::vector<uint32_t> fineIndices;
    for (size_t k = 0; k < scene.meshes.size(); ++k) {
      const Mesh& mesh = scene.meshes[k];
      Draw d;
      d.firstIndex = int(fineIndices.size());
      d.material = mesh.material;
      for (size_t t = 0; t + 2 < mesh.indices.size(); t += 3) {
        const uint32_t i0 = mesh.indices[t], i1 = mesh.indices[t + 1], i2 = mesh.indices[t + 2];
        const glm::vec3 &p0 = mesh.positions[i0], &p1 = mesh.positions[i1], &p2 = mesh.positions[i2];
        const float edge = std::max({glm::length(p1 - p0), glm::length(p2 - p1), glm::length(p0 - p2)});
        const int n = std::clamp(int(std::ceil(edge / maxEdge)), 1, kFineMaxSplit);
        appendSplit(vertexOf(mesh, i0, uint32_t(k)), vertexOf(mesh, i1, uint32_t(k)), vertexOf(mesh, i2, uint32_t(k)),
                    n, fineVertices, fineIndices);
      }
      d.indexCount = int(fineIndices.size()) - d.firstIndex;
      if (d.indexCount > 0) mFineDraws.push_back(d);
    }
    mFineTriangleCount = fineIndices.size() / 3;
    mFineVertices = gl::Buffer(std::max<size_t>(1, fineVertices.size()) * sizeof(Vertex), fineVertices.data(),
                               "scene vertices (fine)");
    mFineIndices = gl::Buffer(std::max<size_t>(1, fineIndices.size()) * sizeof(uint32_t), fineIndices.data(),
                              "scene indices (fine)");
    mFineVao = vertexArrayOf(mFineVertices, mFineIndices, "scene (fine)");
  }
  mVertices = gl::Buffer(vertices.size() * sizeof(Vertex), vertices.data(), "scene vertices");
  mIndices = gl::Buffer(indices.size() * sizeof(uint32_t), indices.data(), "scene indices");
  mVao = vertexArrayOf(mVertices, mIndices, "scene");
  const std::vector<InstanceGpu> instances = instancesOf(scene);
  mInstances = gl::Buffer(instances.size() * sizeof(InstanceGpu), instances.data(), "scene instances");

  for (const Texture& t : scene.textures) {
    gl::Texture tex(t.srgb ? gl::Format::SRGB8_A8 : gl::Format::RGBA8, t.width, t.height, 0, gl::Filter::Linear,
                    t.name);
    // Scene textures are stored top row first; GL's t=0 is the bottom row, and glTF's uv v=0 is the top.
    // Uploading top-first and sampling at (u, v) therefore matches glTF without a flip.
    tex.uploadBytes(t.rgba8.data());
    mTextures.push_back(std::move(tex));
  }
}

void GpuScene::updateInstances(const Scene& scene) {
  const std::vector<InstanceGpu> instances = instancesOf(scene);
  mInstances.update(0, instances.size() * sizeof(InstanceGpu), instances.data());
}

void GpuScene::bindInstances() const { mInstances.bindStorage(ML_BINDING_INSTANCES); }

void GpuScene::drawGeometry() const {
  bindInstances();
  for (const Draw& draw : mDraws) gl::drawTriangles(mVao, draw.indexCount, size_t(draw.firstIndex));
}

void GpuScene::drawWithMaterials(const gl::VertexArray& vao, const std::vector<Draw>& draws,
                                 gl::Program& program) const {
  bindInstances();
  for (const Draw& draw : draws) {
    const Material& m = mMaterials[size_t(draw.material)];
    program.set("uAlbedo", m.albedo);
    if (program.declares("uEmission")) program.set("uEmission", m.emission);  // shaders that need emission
    const gl::Texture* tex = albedoTexture(draw.material);
    program.set("uHasAlbedoTexture", tex ? 1 : 0);
    if (tex) tex->bind(ML_UNIT_ALBEDO_TEXTURE);
    gl::drawTriangles(vao, draw.indexCount, size_t(draw.firstIndex));
  }
}

void GpuScene::drawWithMaterials(gl::Program& program) const { drawWithMaterials(mVao, mDraws, program); }

void GpuScene::drawFineWithMaterials(gl::Program& program) const {
  drawWithMaterials(mFineVao, mFineDraws, program);
}

void GpuScene::drawInstanced(int instances) const {
  bindInstances();
  for (const Draw& draw : mDraws) gl::drawTrianglesInstanced(mVao, draw.indexCount, size_t(draw.firstIndex), instances);
}

const gl::Texture* GpuScene::albedoTexture(int material) const {
  const int t = mMaterials[size_t(material)].albedoTexture;
  return t >= 0 && size_t(t) < mTextures.size() ? &mTextures[size_t(t)] : nullptr;
}

}  // namespace ml
