#include "passes/micro/MicroHierarchyGpu.h"

#include <algorithm>
#include <chrono>
#include <cmath>

#include <glm/gtc/packing.hpp>

#include "core/Log.h"
#include "shared/Bindings.h"
#include "shared/Micro.h"

namespace ml {

static_assert(sizeof(MicroNode) == sizeof(gpu::MicroNodeGpu), "MicroNode is uploaded as MicroNodeGpu");

std::vector<glm::vec3> sceneTriangleAlbedo(const Scene& scene) {
  std::vector<glm::vec3> albedo;
  for (const Mesh& mesh : scene.meshes)
    albedo.insert(albedo.end(), mesh.indices.size() / 3, scene.materials[size_t(mesh.material)].albedo);
  return albedo;
}

bool MicroHierarchyGpu::ensure(const Scene& scene, float leafSize, int roots, const std::string& who) {
  if (mScene == &scene && leafSize == mLeafSize && roots == mRoots) return false;
  mScene = &scene;
  mLeafSize = leafSize;
  mRoots = roots;
  mHierarchy = PointHierarchy::build(TriangleSoup::fromScene(scene), leafSize, roots);
  if (mHierarchy.leafSize() > leafSize * 1.001f)
    logInfo(who + ": " + std::to_string(mHierarchy.leafCount()) + " leaves; leaf size grown to " +
            std::to_string(mHierarchy.leafSize()) + " m to fit");
  mTriangleAlbedo = sceneTriangleAlbedo(scene);
  upload();
  return true;
}

void MicroHierarchyGpu::upload() {
  mBounceCurrent = false;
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
  mBounceCurrent = false;
}

void MicroHierarchyGpu::bind() const {
  mNodes.bindStorage(ML_BINDING_MICRO_NODES);
  mFrontier.bindStorage(ML_BINDING_MICRO_FRONTIER);
  mTriangles.bindStorage(ML_BINDING_MICRO_TRIANGLES);
}

std::vector<glm::uvec4> packBounceNodes(const PointHierarchy& h, const std::vector<glm::vec3>& triangleAlbedo) {
  const std::vector<glm::vec3> means = h.nodeMeans(triangleAlbedo);
  const std::vector<MicroNodeRect> rects = h.nodeRects();
  const std::vector<PointHierarchy::Coverage> coverage = h.nodeCoverage(rects, kMicroCoverageRays);
  std::vector<glm::uvec4> packed(std::max<size_t>(means.size(), 1), glm::uvec4(0u));
  // Half precision keeps 11 bits: a margin of 2^-9 (and a little for the tangent's own rounding) keeps every leaf in.
  auto up = [](float e, float r) { return e * (1.0f + 1.0f / 512.0f) + 1e-3f * r; };
  for (size_t i = 0; i < means.size(); ++i) {
    const float r = h.nodes()[i].radius;
    const uint32_t albedo = glm::packUnorm4x8(glm::vec4(glm::clamp(means[i], glm::vec3(0.0f), glm::vec3(1.0f)), 0.0f));
    // A thick node: its box's axis and the tangent's angle; a flat one: the rectangle's tangent.
    const bool thick = h.nodes()[i].thick(uint32_t(i));
    packed[i] = glm::uvec4(albedo | (coverage[i].box ? 1u << 24 : 0u) | (thick ? rects[i].angle << 25 : 0u),
                           glm::packHalf2x16(glm::vec2(up(rects[i].halfW, r), coverage[i].fraction)),
                           packOctahedral(thick ? rects[i].axis : rects[i].tangent),
                           glm::packHalf2x16(glm::vec2(up(rects[i].halfU, r), up(rects[i].halfV, r))));
  }
  return packed;
}

const std::vector<glm::uvec4>& MicroHierarchyGpu::bounceNodes() {
  if (!mBounceCurrent) {
    const auto start = std::chrono::steady_clock::now();
    mBouncePacked = packBounceNodes(mHierarchy, mTriangleAlbedo);
    logInfo("micro: bounce node data (albedo, rectangles, coverage) of ", mHierarchy.nodes().size(), " nodes in ",
             std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - start).count(), " ms");
    if (mBounceNodes.size() == mBouncePacked.size() * sizeof(glm::uvec4))
      mBounceNodes.update(0, mBounceNodes.size(), mBouncePacked.data());
    else
      mBounceNodes = gl::Buffer(mBouncePacked.size() * sizeof(glm::uvec4), mBouncePacked.data(), "micro bounce nodes");
    mBounceCurrent = true;
  }
  return mBouncePacked;
}

void MicroHierarchyGpu::bindBounceNodes() {
  bounceNodes();
  mBounceNodes.bindStorage(ML_BINDING_MICRO_BOUNCE_NODES);
}

}  // namespace ml
