// Procedural shapes and transform baking: normals, winding, and the T * R * S order.
#include <gtest/gtest.h>

#include <cmath>

#include "SceneTestUtil.h"
#include "scene/Shapes.h"

namespace ml {
namespace {

void expectNear(const glm::vec3& a, const glm::vec3& b, float eps = 1e-5f) {
  EXPECT_NEAR(a.x, b.x, eps);
  EXPECT_NEAR(a.y, b.y, eps);
  EXPECT_NEAR(a.z, b.z, eps);
}

TEST(Shapes, Quad) {
  const Mesh q = makeQuad({2.0f, 4.0f});
  ASSERT_EQ(q.positions.size(), 4u);
  ASSERT_EQ(q.indices.size(), 6u);
  for (const auto& n : q.normals) expectNear(n, {0, 0, 1});
  expectNear(q.positions[0], {-1, -2, 0});
  EXPECT_EQ(q.uvs[0], glm::vec2(0, 0));
  test::expectConsistentWinding(q);
}

TEST(Shapes, QuadRotatedMinus90AboutXFacesUp) {
  Mesh q = makeQuad({2.0f, 2.0f});
  transformMesh(q, composeTransform({0, 0, 0}, {1, 0, 0}, -90.0f, glm::vec3(1.0f)));
  for (const auto& n : q.normals) expectNear(n, {0, 1, 0});
  for (const auto& p : q.positions) EXPECT_NEAR(p.y, 0.0f, 1e-6f);
  test::expectConsistentWinding(q);
}

TEST(Shapes, TransformOrderIsScaleRotateTranslate) {
  // p = (1, 0, 0): scale (2, 3, 4) -> (2, 0, 0); rotate 90 about +z (right-handed) -> (0, 2, 0); translate ->
  // (10, 2, 0).
  const glm::mat4 m = composeTransform({10, 0, 0}, {0, 0, 2}, 90.0f, {2, 3, 4});
  expectNear(glm::vec3(m * glm::vec4(1, 0, 0, 1)), {10, 2, 0});
  // (0, 1, 0) -> (0, 3, 0) -> (-3, 0, 0) -> (7, 0, 0).
  expectNear(glm::vec3(m * glm::vec4(0, 1, 0, 1)), {7, 0, 0});
}

TEST(Shapes, NonUniformScaleUsesInverseTranspose) {
  // A 45-degree sloped quad squashed in y: normals must stay perpendicular to the surface.
  Mesh q = makeQuad({1.0f, 1.0f});
  const glm::mat4 m = glm::mat4(glm::vec4(1, 0, 0, 0), glm::vec4(0, 0.25f, 0, 0), glm::vec4(0, 0, 1, 0),
                                glm::vec4(0, 0, 0, 1)) *
                      composeTransform({0, 0, 0}, {1, 0, 0}, -45.0f, glm::vec3(1.0f));
  transformMesh(q, m);
  const glm::vec3 e1 = q.positions[1] - q.positions[0], e2 = q.positions[3] - q.positions[0];
  for (const auto& n : q.normals) {
    EXPECT_NEAR(glm::dot(n, glm::normalize(e1)), 0.0f, 1e-5f);
    EXPECT_NEAR(glm::dot(n, glm::normalize(e2)), 0.0f, 1e-5f);
    EXPECT_NEAR(glm::length(n), 1.0f, 1e-5f);
  }
  test::expectConsistentWinding(q);
}

TEST(Shapes, MirrorFlipsWinding) {
  Mesh q = makeQuad({1.0f, 1.0f});
  const glm::mat4 mirror =
      glm::mat4(glm::vec4(-1, 0, 0, 0), glm::vec4(0, 1, 0, 0), glm::vec4(0, 0, 1, 0), glm::vec4(0, 0, 0, 1));
  transformMesh(q, mirror);
  for (const auto& n : q.normals) expectNear(n, {0, 0, 1});
  test::expectConsistentWinding(q);
}

TEST(Shapes, SingularTransformGivesNoNaN) {
  Mesh b = makeBox(glm::vec3(1.0f));
  transformMesh(b, glm::mat4(glm::vec4(1, 0, 0, 0), glm::vec4(0, 0, 0, 0), glm::vec4(0, 0, 1, 0),
                             glm::vec4(0, 0, 0, 1)));  // flattens y
  for (const auto& n : b.normals) {
    EXPECT_TRUE(std::isfinite(n.x + n.y + n.z));
    EXPECT_NEAR(glm::length(n), 1.0f, 1e-5f);
  }
}

TEST(Shapes, BoxNormalsUnitAndOutward) {
  const glm::vec3 size(0.6f, 1.2f, 0.4f);
  Mesh b = makeBox(size);
  ASSERT_EQ(b.positions.size(), 24u);
  ASSERT_EQ(b.indices.size(), 36u);
  int perAxis[3] = {0, 0, 0};
  for (size_t i = 0; i < b.positions.size(); ++i) {
    const glm::vec3& n = b.normals[i];
    EXPECT_NEAR(glm::length(n), 1.0f, 1e-6f);
    // Flat: axis-aligned; outward: the vertex lies on the face the normal points out of.
    const int axis = std::abs(n.x) > 0.5f ? 0 : std::abs(n.y) > 0.5f ? 1 : 2;
    ++perAxis[axis];
    EXPECT_NEAR(b.positions[i][axis], 0.5f * size[axis] * n[axis], 1e-6f);
  }
  for (int a = 0; a < 3; ++a) EXPECT_EQ(perAxis[a], 8);
  test::expectConsistentWinding(b);
  // Still outward after a rotation and translation.
  transformMesh(b, composeTransform({0.35f, 0.3f, 0.35f}, {0, 1, 0}, -18.0f, glm::vec3(1.0f)));
  for (size_t i = 0; i < b.positions.size(); ++i)
    EXPECT_GT(glm::dot(b.normals[i], b.positions[i] - glm::vec3(0.35f, 0.3f, 0.35f)), 0.0f);
  test::expectConsistentWinding(b);
}

TEST(Shapes, IcosphereOutwardAndInward) {
  for (int subdivisions = 0; subdivisions <= 4; ++subdivisions) {
    for (bool inward : {false, true}) {
      SCOPED_TRACE(testing::Message() << "subdivisions " << subdivisions << " inward " << inward);
      const float r = 1.7f;
      const Mesh s = makeIcosphere(r, subdivisions, inward);
      EXPECT_EQ(s.indices.size() / 3, 20u << (2 * subdivisions));
      // Euler: V - E + F = 2, E = 3F/2.
      EXPECT_EQ(s.positions.size(), 2 + s.indices.size() / 3 / 2);
      for (size_t i = 0; i < s.positions.size(); ++i) {
        EXPECT_NEAR(glm::length(s.positions[i]), r, 1e-5f);
        const glm::vec3 expected = (inward ? -1.0f : 1.0f) * s.positions[i] / r;
        expectNear(s.normals[i], expected);
        EXPECT_TRUE(s.uvs[i].x >= 0.0f && s.uvs[i].x <= 1.0f && s.uvs[i].y >= 0.0f && s.uvs[i].y <= 1.0f);
      }
      test::expectConsistentWinding(s);
    }
  }
}

TEST(Shapes, FaceNormalOfDegenerateTriangleIsFallback) {
  expectNear(faceNormal({0, 0, 0}, {1, 1, 1}, {2, 2, 2}), {0, 0, 1});
  expectNear(faceNormal({0, 0, 0}, {1, 0, 0}, {0, 1, 0}), {0, 0, 1});
  expectNear(faceNormal({0, 0, 0}, {0, 1, 0}, {1, 0, 0}), {0, 0, -1});
}

}  // namespace
}  // namespace ml
