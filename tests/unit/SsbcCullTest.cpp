// ssbc's node bound (passes/ssbc/SsbcMath.h, twin of residualNodeBound in glsl/passes/ssbc/ssbc.glsl): no point of a
// node — within its sphere, its normal within the spread of the mean — has a geometry term above the bound, so a
// node whose bound is <= b adds exactly nothing and ssbc.cull may skip it; and the bound culls what the bounding
// sphere alone (|c − x| − r >= 1/√b) does not.
#include <gtest/gtest.h>

#include <random>

#include "passes/ssbc/SsbcMath.h"

namespace ml {
namespace {

double geometry(const glm::dvec3& x, const glm::dvec3& nx, const glm::dvec3& y, const glm::dvec3& ny) {
  const glm::dvec3 d = y - x;
  const double d2 = glm::dot(d, d);
  if (d2 <= 0.0) return 0.0;
  const glm::dvec3 w = d / std::sqrt(d2);
  return std::max(glm::dot(nx, w), 0.0) * std::max(-glm::dot(ny, w), 0.0) / d2;
}

glm::vec3 randomUnit(std::mt19937& rng) {
  std::normal_distribution<float> g;
  for (;;) {
    const glm::vec3 v(g(rng), g(rng), g(rng));
    if (glm::dot(v, v) > 1e-6f) return glm::normalize(v);
  }
}

// A unit vector within angle `angle` of axis; `edge`: on the cone's boundary (the extreme normals).
glm::vec3 randomInCone(std::mt19937& rng, const glm::vec3& axis, float angle, bool edge) {
  std::uniform_real_distribution<float> u(0.0f, 1.0f);
  const glm::vec3 t = glm::normalize(std::abs(axis.x) > 0.5f ? glm::cross(axis, glm::vec3(0, 1, 0))
                                                                 : glm::cross(axis, glm::vec3(1, 0, 0)));
  const glm::vec3 b = glm::cross(axis, t);
  const float cosA = std::cos(std::min(angle, 3.1415926f));
  const float c = edge ? cosA : 1.0f - u(rng) * (1.0f - cosA), s = std::sqrt(std::max(1.0f - c * c, 0.0f));
  const float phi = 6.2831853f * u(rng);
  return glm::normalize(c * axis + s * (std::cos(phi) * t + std::sin(phi) * b));
}

struct Node {
  glm::vec3 x, nx, c, mean;
  float r, spread;
};

Node randomNode(std::mt19937& rng) {
  std::uniform_real_distribution<float> u(0.0f, 1.0f);
  Node n;
  n.x = glm::vec3(u(rng), u(rng), u(rng)) * 2.0f;
  n.nx = randomUnit(rng);
  const float dist = 0.01f + 1.2f * u(rng) * u(rng);
  n.c = n.x + dist * randomUnit(rng);
  n.r = dist * (u(rng) < 0.1f ? 1.2f * u(rng) : 0.6f * u(rng));
  n.mean = randomUnit(rng);
  n.spread = u(rng) < 0.3f ? 0.0f : 1.6f * u(rng) * u(rng);
  return n;
}

// The largest G over samples of the node: points in its sphere (a third on its surface), normals in its cone (a
// third on its boundary).
double sampledMax(std::mt19937& rng, const Node& n, int samples) {
  std::uniform_real_distribution<float> u(0.0f, 1.0f);
  double worst = 0.0;
  for (int i = 0; i < samples; ++i) {
    const float radius = i % 3 == 0 ? n.r : n.r * std::cbrt(u(rng));
    const glm::vec3 y = n.c + radius * randomUnit(rng);
    const glm::vec3 ny = randomInCone(rng, n.mean, n.spread, i % 3 == 1);
    worst = std::max(worst, geometry(n.x, n.nx, y, ny));
  }
  return worst;
}

TEST(SsbcCull, NoPointOfANodeExceedsItsBound) {
  std::mt19937 rng(7);
  const float b = 4.0f, boundingRadius = 0.5f;
  int culled = 0, culledInsideSphere = 0, nodes = 0;
  for (int k = 0; k < 4000; ++k) {
    const Node n = randomNode(rng);
    const float bound = residualNodeBound(n.x, n.nx, n.c, n.r, n.mean, n.spread);
    const double worst = sampledMax(rng, n, 300);
    ASSERT_LE(worst, double(bound)) << "case " << k << ": r " << n.r << ", |c − x| " << glm::length(n.c - n.x)
                                    << ", spread " << n.spread;
    ++nodes;
    if (bound <= b) {
      ++culled;
      if (glm::length(n.c - n.x) - n.r < boundingRadius) ++culledInsideSphere;
    }
  }
  std::printf("%d of %d nodes bounded by b = 4; %d of them reach into the bounding sphere\n", culled, nodes,
              culledInsideSphere);
  // The bound must do work the bounding sphere does not (else ssbc.cull would save nothing).
  EXPECT_GT(culledInsideSphere, 200);
}

TEST(SsbcCull, TheBoundIsTightForAPointAndCatchesAWrongOne) {
  std::mt19937 rng(11);
  // A point with one normal (r = 0, spread = 0): the bound is G itself, within the margins.
  for (int k = 0; k < 500; ++k) {
    Node n = randomNode(rng);
    n.r = 0.0f;
    n.spread = 0.0f;
    const double g = geometry(n.x, n.nx, n.c, n.mean);
    const float bound = residualNodeBound(n.x, n.nx, n.c, n.r, n.mean, n.spread);
    EXPECT_GE(double(bound), g);
    if (g > 0.1) {
      EXPECT_LE(double(bound), 1.01 * g + 3e-3 / glm::dot(n.c - n.x, n.c - n.x)) << "case " << k;
    }
  }
  // The same bound without widening the angles by the sphere's half-angle β is wrong, and the sampling sees it:
  // the test above can fail.
  int violated = 0;
  for (int k = 0; k < 2000; ++k) {
    Node n = randomNode(rng);
    const glm::vec3 w = glm::normalize(n.c - n.x);
    const float dist = glm::length(n.c - n.x);
    if (dist <= n.r * 1.01f) continue;
    const float ax = std::acos(std::clamp(glm::dot(n.nx, w), -1.0f, 1.0f));
    const float ay = std::acos(std::clamp(-glm::dot(n.mean, w), -1.0f, 1.0f)) - n.spread;
    const float wrong = (ax >= 1.5707963f ? 0.0f : std::cos(std::max(ax, 0.0f))) *
                        (ay >= 1.5707963f ? 0.0f : std::cos(std::max(ay, 0.0f))) / ((dist - n.r) * (dist - n.r));
    if (sampledMax(rng, n, 300) > double(wrong)) ++violated;
  }
  EXPECT_GT(violated, 20);
}

}  // namespace
}  // namespace ml
