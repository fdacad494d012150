// The exact per-tile culling test of vpl_gather (passes/vpl_gather/GatherCullMath.h, twin of cull.comp): a VPL it
// rejects adds exactly nothing to any receiver within the tile's bounds, and it rejects what it should.
#include <gtest/gtest.h>

#include <random>

#include "passes/vpl_gather/GatherCullMath.h"

namespace ml {
namespace {

// The two cosines the gather multiplies (clamped at zero); a VPL contributes only when both are positive.
bool contributes(const glm::vec3& x, const glm::vec3& nx, const glm::vec3& y, const glm::vec3& ny, bool inMedium) {
  const glm::vec3 w = y - x;
  if (glm::dot(w, w) <= 0.0f) return false;
  const glm::vec3 d = glm::normalize(w);
  const float cosX = glm::dot(nx, d), cosY = inMedium ? 1.0f : glm::dot(ny, -d);
  return cosX > 0.0f && cosY > 0.0f;
}

glm::vec3 randomUnit(std::mt19937& rng) {
  std::normal_distribution<float> g;
  for (;;) {
    const glm::vec3 v(g(rng), g(rng), g(rng));
    if (glm::dot(v, v) > 1e-6f) return glm::normalize(v);
  }
}

// A unit vector within angle acos(cosAngle) of axis.
glm::vec3 randomInCone(std::mt19937& rng, const glm::vec3& axis, float cosAngle) {
  std::uniform_real_distribution<float> u(0.0f, 1.0f);
  const glm::vec3 t = glm::normalize(std::abs(axis.x) > 0.5f ? glm::cross(axis, glm::vec3(0, 1, 0))
                                                                 : glm::cross(axis, glm::vec3(1, 0, 0)));
  const glm::vec3 b = glm::cross(axis, t);
  const float c = 1.0f - u(rng) * (1.0f - cosAngle), s = std::sqrt(std::max(1.0f - c * c, 0.0f));
  const float phi = 6.2831853f * u(rng);
  return glm::normalize(c * axis + s * (std::cos(phi) * t + std::sin(phi) * b));
}

TEST(GatherCull, RejectedVplsContributeNothingAnywhereInTheTile) {
  std::mt19937 rng(11);
  std::uniform_real_distribution<float> u(-1.0f, 1.0f), u01(0.0f, 1.0f);
  int culled = 0, cases = 0, culledByHemisphere = 0, culledByFacing = 0;
  for (int c = 0; c < 4000; ++c) {
    CullTile tile;
    const glm::vec3 center(u(rng), u(rng), u(rng));
    const glm::vec3 half = glm::vec3(u01(rng), u01(rng), u01(rng)) * (c % 2 ? 0.02f : 0.3f);
    tile.lo = center - half;
    tile.hi = center + half;
    tile.axis = randomUnit(rng);
    const float angle = u01(rng) * 1.5f;  // up to ~86 degrees
    tile.cosAngle = c % 5 == 0 ? -1.0f : std::cos(angle);
    const glm::vec3 y = center + 2.0f * glm::vec3(u(rng), u(rng), u(rng));
    const glm::vec3 ny = randomUnit(rng);
    const bool inMedium = c % 7 == 0;
    ++cases;
    if (vplMayLightTile(tile, y, ny, inMedium, true)) continue;
    ++culled;
    // Which rule rejected it (for the coverage check below).
    CullTile noCone = tile;
    noCone.cosAngle = -1.0f;
    if (!vplMayLightTile(noCone, y, ny, inMedium, true)) ++culledByHemisphere;
    else ++culledByFacing;
    // Corners, faces and random interior points, with normals on the cone's rim and inside it.
    for (int s = 0; s < 400; ++s) {
      glm::vec3 x;
      for (int k = 0; k < 3; ++k) {
        const float r = s < 8 ? ((s >> k) & 1 ? 1.0f : -1.0f) : u(rng);
        x[k] = center[k] + r * half[k];
      }
      const float cosRim = tile.cosAngle > 0.0f ? tile.cosAngle : -1.0f;
      const glm::vec3 nx = s % 2 ? randomInCone(rng, tile.axis, std::max(cosRim, -1.0f)) : randomUnit(rng);
      if (tile.cosAngle > 0.0f && glm::dot(nx, tile.axis) < tile.cosAngle) continue;  // outside the cone
      ASSERT_FALSE(contributes(x, nx, y, ny, inMedium))
          << "case " << c << ": a culled VPL lights a receiver inside the tile's bounds";
    }
  }
  // The test means something only if both rules fire often.
  EXPECT_GT(culled, cases / 10);
  EXPECT_GT(culledByHemisphere, 100);
  EXPECT_GT(culledByFacing, 100);
}

TEST(GatherCull, ObviousCases) {
  CullTile floor;  // a patch of floor facing up
  floor.lo = {-0.5f, 0.0f, -0.5f};
  floor.hi = {0.5f, 0.0f, 0.5f};
  floor.axis = {0.0f, 1.0f, 0.0f};
  floor.cosAngle = std::cos(0.1f);
  // A ceiling VPL facing down lights it; facing up (away) does not.
  EXPECT_TRUE(vplMayLightTile(floor, {0, 2, 0}, {0, -1, 0}, false, true));
  EXPECT_FALSE(vplMayLightTile(floor, {0, 2, 0}, {0, 1, 0}, false, true));
  // A VPL below the floor is behind every receiver normal, medium or not.
  EXPECT_FALSE(vplMayLightTile(floor, {0, -1, 0}, {0, 1, 0}, false, true));
  EXPECT_FALSE(vplMayLightTile(floor, {0, -1, 0}, {0, 0, 0}, true, true));
  // An unused slot never lights.
  EXPECT_FALSE(vplMayLightTile(floor, {0, 2, 0}, {0, -1, 0}, false, false));
  // A wall VPL at floor height, facing into the room, may graze the floor: no normal cone test without a cone.
  CullTile any = floor;
  any.cosAngle = -1.0f;
  EXPECT_TRUE(vplMayLightTile(any, {2, 0.5f, 0}, {-1, 0, 0}, false, true));
  EXPECT_EQ(cullWords(0), 1);
  EXPECT_EQ(cullWords(32), 1);
  EXPECT_EQ(cullWords(33), 2);
}

}  // namespace
}  // namespace ml
