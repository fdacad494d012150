#pragma once
// Helpers shared by the scene unit tests.
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <glm/glm.hpp>
#include <random>
#include <string>

#include "core/Properties.h"
#include "render/BuiltinProperties.h"
#include "scene/Scene.h"
#include "TestSupport.h"

namespace ml::test {

// The program's own registry: scene files are validated against the settings the renderer really has (a copy
// here drifted as passes were added).
inline const PropertyRegistry& sceneTestRegistry() { return builtinProperties(); }

// Every triangle of `mesh` is counter-clockwise around its vertex normals (edge cross product . normal > 0)
// unless it has zero area; every normal is unit length.
inline void expectConsistentWinding(const Mesh& mesh) {
  ASSERT_EQ(mesh.positions.size(), mesh.normals.size()) << mesh.name;
  ASSERT_EQ(mesh.positions.size(), mesh.uvs.size()) << mesh.name;
  ASSERT_EQ(mesh.indices.size() % 3, 0u) << mesh.name;
  for (const auto& n : mesh.normals) ASSERT_NEAR(glm::length(n), 1.0f, 1e-4f) << mesh.name;
  for (size_t t = 0; t < mesh.indices.size(); t += 3) {
    const uint32_t a = mesh.indices[t], b = mesh.indices[t + 1], c = mesh.indices[t + 2];
    ASSERT_LT(std::max({a, b, c}), mesh.positions.size()) << mesh.name;
    const glm::vec3 cr =
        glm::cross(mesh.positions[b] - mesh.positions[a], mesh.positions[c] - mesh.positions[a]);
    if (glm::length(cr) < 1e-12f) continue;  // zero area: no orientation to check
    const glm::vec3 n = mesh.normals[a] + mesh.normals[b] + mesh.normals[c];
    EXPECT_GT(glm::dot(cr, n), 0.0f) << mesh.name << " triangle " << t / 3;
  }
}

}  // namespace ml::test

// The glTF assets live beside the repository (../shared/assets), not in it: tests that read them are skipped,
// loudly, on a checkout without that folder.
#define ML_REQUIRE_ASSETS()                                                                  \
  do {                                                                                       \
    if (!std::filesystem::exists(ML_ASSETS_DIR)) GTEST_SKIP() << "assets not found at " ML_ASSETS_DIR; \
  } while (0)
