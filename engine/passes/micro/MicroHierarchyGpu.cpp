#include "passes/micro/MicroHierarchyGpu.h"

#include <glm/gtc/packing.hpp>

#include "core/Log.h"
#include "shared/Bindings.h"
#include "shared/Micro.h"

namespace ml {

static_assert(sizeof(MicroNode) == sizeof(gpu::MicroNodeGpu), "MicroNode is uploaded as MicroNodeGpu");

bool MicroHierarchyGpu::ensure(const Scene& scene, float leafSize, int roots, const std::string& who) {
  if (mScene == &scene && leafSize == mLeafSize && roots == mRoots) return false;
  mScene = &scene;
  mLeafSize = leafSize;
  mRoots = roots;
  mHierarchy = PointHierarchy::build(TriangleSoup::fromScene(scene), leafSize, roots);
  if (mHierarchy.leafSize() > leafSize * 1.001f)
    logInfo(who + ": " + std::to_string(mHierarchy.leafCount()) + " leaves; leaf size grown to " +
            std::to_string(mHierarchy.leafSize()) + " m to fit");
  // Per triangle of TriangleSoup::fromScene (meshes in order): its material's albedo (textures not averaged).
  mTriangleAlbedo.clear();
  for (const Mesh& mesh : scene.meshes) {
    const glm::vec3 albedo = scene.materials[size_t(mesh.material)].albedo;
    mTriangleAlbedo.insert(mTriangleAlbedo.end(), mesh.indices.size() / 3, albedo);
  }
  upload();
  return true;
}

void MicroHierarchyGpu::upload() {
  mAlbedoCurrent = false;
  const std::vector<MicroNode>& nodes = mHierarchy.nodes();
  if (nodes.empty()) {
    const MicroNode none{};
    mNodes = gl::Buffer(sizeof(MicroNode), &none, "micro nodes");
    const uint32_t zero = 0;
    mFrontier = gl::Buffer(sizeof(uint32_t), &zero, "micro frontier");
    const glm::vec4 corner(0.0f);
    mTriangles = gl::Buffer(sizeof(corner), &corner, "micro triangles");
    return;
  }
  mNodes = gl::Buffer(nodes.size() * sizeof(MicroNode), nodes.data(), "micro nodes");
  mFrontier = gl::Buffer(mHierarchy.frontier().size() * sizeof(uint32_t), mHierarchy.frontier().data(),
                         "micro frontier");
  const std::vector<glm::vec4>& triangles = mHierarchy.triangles();
  mTriangles = gl::Buffer(triangles.size() * sizeof(glm::vec4), triangles.data(), "micro triangles");
}

void MicroHierarchyGpu::refit(const TriangleSoup& moved) {
  if (mHierarchy.nodes().empty()) return;
  mHierarchy.refit(moved);
  mNodes.update(0, mHierarchy.nodes().size() * sizeof(MicroNode), mHierarchy.nodes().data());
  mTriangles.update(0, mHierarchy.triangles().size() * sizeof(glm::vec4), mHierarchy.triangles().data());
  mAlbedoCurrent = false;
}

void MicroHierarchyGpu::bind() const {
  mNodes.bindStorage(ML_BINDING_MICRO_NODES);
  mFrontier.bindStorage(ML_BINDING_MICRO_FRONTIER);
  mTriangles.bindStorage(ML_BINDING_MICRO_TRIANGLES);
}

void MicroHierarchyGpu::bindAlbedo(unsigned binding) {
  if (!mAlbedoCurrent) {
    const std::vector<glm::vec3> means = mHierarchy.nodeMeans(mTriangleAlbedo);
    std::vector<glm::uvec2> packed(std::max<size_t>(means.size(), 1), glm::uvec2(0u));
    for (size_t i = 0; i < means.size(); ++i)
      packed[i] = glm::uvec2(glm::packHalf2x16(glm::vec2(means[i].r, means[i].g)),
                             glm::packHalf2x16(glm::vec2(means[i].b, 0.0f)));
    if (mAlbedo.size() == packed.size() * sizeof(glm::uvec2))
      mAlbedo.update(0, mAlbedo.size(), packed.data());
    else
      mAlbedo = gl::Buffer(packed.size() * sizeof(glm::uvec2), packed.data(), "micro node albedo");
    mAlbedoCurrent = true;
  }
  mAlbedo.bindStorage(binding);
}

}  // namespace ml
