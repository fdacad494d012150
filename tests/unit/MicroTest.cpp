// Micro-rendering's point hierarchy and cut traversal on the CPU (engine/passes/micro): the hierarchy's invariants
// (leaf spheres hold their sub-triangles, which tile every triangle; spheres hold their children; depth-first skip
// indices; a frontier that covers each leaf once; refit follows moved vertices), and the traversal against a ray
// cast of the same triangles, texel by texel.
#include <gtest/gtest.h>

#include <cmath>
#include <random>

#include "passes/micro/MicroMath.h"
#include "passes/micro/PointHierarchy.h"

namespace ml {
namespace {

void addQuad(TriangleSoup& s, glm::vec3 o, glm::vec3 u, glm::vec3 v) {
  const uint32_t b = uint32_t(s.positions.size());
  s.positions.insert(s.positions.end(), {o, o + u, o + u + v, o + v});
  s.indices.insert(s.indices.end(), {b, b + 1, b + 2, b, b + 2, b + 3});
}

// A floor, a wall, a small tilted triangle and a degenerate one.
TriangleSoup testSoup() {
  TriangleSoup s;
  addQuad(s, {-1, -1, 0}, {2, 0, 0}, {0, 2, 0});
  addQuad(s, {-1, 1, 0}, {2, 0, 0}, {0, 0, 1.5f});
  const uint32_t b = uint32_t(s.positions.size());
  s.positions.insert(s.positions.end(), {{0.1f, 0.2f, 0.3f}, {0.25f, 0.2f, 0.35f}, {0.1f, 0.33f, 0.5f}});
  s.positions.insert(s.positions.end(), {{0, 0, 1}, {0, 0, 1}, {0, 0, 1}});
  s.indices.insert(s.indices.end(), {b, b + 1, b + 2, b + 3, b + 4, b + 5});
  return s;
}

glm::vec3 corner(const TriangleSoup& s, const MicroLeafSource& src, int k) {
  const glm::vec3 a = s.positions[s.indices[3 * src.triangle]], b = s.positions[s.indices[3 * src.triangle + 1]],
                  c = s.positions[s.indices[3 * src.triangle + 2]];
  const glm::vec2 uv = src.corners[k];
  return (1.0f - uv.x - uv.y) * a + uv.x * b + uv.y * c;
}

double triangleArea(glm::vec3 a, glm::vec3 b, glm::vec3 c) { return 0.5 * double(glm::length(glm::cross(b - a, c - a))); }

void expectInvariants(const PointHierarchy& h, const TriangleSoup& soup, float leafSize) {
  const auto& nodes = h.nodes();
  ASSERT_FALSE(nodes.empty());
  EXPECT_EQ(nodes[0].skip, nodes.size());
  EXPECT_EQ(nodes.size(), 2 * h.leafCount() - 1);
  // Leaves: in depth-first order, each the disc of its source sub-triangle.
  size_t leaf = 0;
  std::vector<double> areaByTriangle(soup.triangleCount(), 0.0);
  for (uint32_t i = 0; i < nodes.size(); ++i) {
    const MicroNode& n = nodes[i];
    if (!n.leaf(i)) {
      const MicroNode& left = nodes[i + 1];
      ASSERT_LT(left.skip, n.skip);
      const MicroNode& right = nodes[left.skip];
      EXPECT_EQ(right.skip, n.skip) << "two children per inner node";
      for (const MicroNode* child : {&left, &right})
        EXPECT_LE(glm::length(child->center - n.center) + child->radius, n.radius * (1.0f + 1e-5f) + 1e-6f);
      EXPECT_EQ(n.leafIndex, kMicroInner);
      continue;
    }
    ASSERT_LT(leaf, h.leafCount());
    ASSERT_EQ(n.leafIndex, leaf);
    const MicroLeafSource& src = h.sources()[leaf];
    const glm::vec3 p0 = corner(soup, src, 0), p1 = corner(soup, src, 1), p2 = corner(soup, src, 2);
    int k = 0;
    for (const glm::vec3& p : {p0, p1, p2}) {
      EXPECT_LE(glm::length(p - n.center), n.radius * (1.0f + 1e-5f) + 1e-7f) << "the sphere holds the sub-triangle";
      EXPECT_LE(glm::length(glm::vec3(h.triangles()[3 * leaf + size_t(k++)]) - p), 1e-6f) << "the GPU's corners";
    }
    ++leaf;
    for (int e = 0; e < 3; ++e)
      EXPECT_LE(glm::length(corner(soup, src, e) - corner(soup, src, (e + 1) % 3)), leafSize * 1.0001f);
    areaByTriangle[src.triangle] += triangleArea(p0, p1, p2);
  }
  EXPECT_EQ(leaf, h.leafCount());
  for (size_t t = 0; t < soup.triangleCount(); ++t) {
    const double area = triangleArea(soup.positions[soup.indices[3 * t]], soup.positions[soup.indices[3 * t + 1]],
                                     soup.positions[soup.indices[3 * t + 2]]);
    EXPECT_NEAR(areaByTriangle[t], area, 1e-5 * area + 1e-9) << "the sub-triangles tile triangle " << t;
  }
  // Frontier: disjoint subtrees in order, covering every node below them and every leaf.
  uint32_t next = 0;
  size_t leavesCovered = 0;
  for (uint32_t r : h.frontier()) {
    EXPECT_GE(r, next);
    for (uint32_t i = r; i < nodes[r].skip; ++i) leavesCovered += nodes[i].leaf(i);
    next = nodes[r].skip;
  }
  EXPECT_EQ(leavesCovered, h.leafCount());
}

TEST(MicroHierarchy, LeafDiscsTileEveryTriangleAndSpheresHoldTheirChildren) {
  const TriangleSoup soup = testSoup();
  for (float leafSize : {0.5f, 0.1f, 0.03f}) {
    for (int roots : {1, 7, 64}) {
      const PointHierarchy h = PointHierarchy::build(soup, leafSize, roots);
      SCOPED_TRACE(testing::Message() << "leaf size " << leafSize << ", roots " << roots);
      EXPECT_EQ(h.leafSize(), leafSize);
      expectInvariants(h, soup, leafSize);
      EXPECT_GE(h.frontier().size(), size_t(std::min(roots, int(h.leafCount()))));
      EXPECT_LE(h.frontier().size(), size_t(2 * roots));
    }
  }
  // Degenerate triangles make no leaves; an empty soup an empty hierarchy.
  TriangleSoup flat;
  flat.positions = {{0, 0, 0}, {1, 0, 0}, {2, 0, 0}};
  flat.indices = {0, 1, 2};
  EXPECT_TRUE(PointHierarchy::build(flat, 0.1f, 4).nodes().empty());
  EXPECT_TRUE(PointHierarchy::build(TriangleSoup{}, 0.1f, 4).frontier().empty());
}

TEST(MicroHierarchy, NodeMeansWeighTheLeavesByArea) {
  // Two quads of areas 1 and 4 with values 1 and 0.25 (red), and 0 and 1 (green): the root's mean is the area-weighted
  // one, (1 + 4 · 0.25) / 5 = 0.4 and 4 / 5 = 0.8; every leaf keeps its triangle's value.
  TriangleSoup soup;
  addQuad(soup, glm::vec3(0.0f), glm::vec3(1.0f, 0.0f, 0.0f), glm::vec3(0.0f, 1.0f, 0.0f));
  addQuad(soup, glm::vec3(3.0f, 0.0f, 0.0f), glm::vec3(2.0f, 0.0f, 0.0f), glm::vec3(0.0f, 0.0f, 2.0f));
  const std::vector<glm::vec3> perTriangle = {{1.0f, 0.0f, 0.5f}, {1.0f, 0.0f, 0.5f}, {0.25f, 1.0f, 0.5f},
                                              {0.25f, 1.0f, 0.5f}};
  const PointHierarchy h = PointHierarchy::build(soup, 0.3f, 4);
  const std::vector<glm::vec3> means = h.nodeMeans(perTriangle);
  ASSERT_EQ(means.size(), h.nodes().size());
  EXPECT_NEAR(means[0].r, 0.4f, 1e-5f);
  EXPECT_NEAR(means[0].g, 0.8f, 1e-5f);
  EXPECT_NEAR(means[0].b, 0.5f, 1e-6f);
  for (size_t i = 0; i < h.nodes().size(); ++i) {
    const MicroNode& n = h.nodes()[i];
    if (n.leaf(uint32_t(i))) {
      EXPECT_EQ(means[i], perTriangle[h.sources()[n.leafIndex].triangle]) << "leaf " << i;
    } else {
      EXPECT_GE(means[i].r, 0.25f - 1e-5f);
      EXPECT_LE(means[i].r, 1.0f + 1e-5f);
    }
  }
}

void addCube(TriangleSoup& s, glm::vec3 lo, float a) {
  const glm::vec3 x(a, 0, 0), y(0, a, 0), z(0, 0, a);
  addQuad(s, lo, y, x);
  addQuad(s, lo + z, x, y);
  addQuad(s, lo, x, z);
  addQuad(s, lo + y, z, x);
  addQuad(s, lo, z, y);
  addQuad(s, lo + x, y, z);
}

TEST(MicroHierarchy, CoverageOfThickNodes) {
  // A closed cube: every ray through its box meets it (coverage 1, splatted as the box; its bounding sphere's disc
  // would be covered only about 40 %). Eight small cubes at the corners of a large cell: the root's box is mostly
  // gaps.
  TriangleSoup cube;
  addCube(cube, glm::vec3(0.0f), 1.0f);
  const PointHierarchy h = PointHierarchy::build(cube, 0.3f, 1);
  const std::vector<PointHierarchy::Coverage> c = h.nodeCoverage(h.nodeRects(), 256);
  ASSERT_FALSE(c.empty());
  EXPECT_TRUE(c[0].box);
  EXPECT_GT(c[0].fraction, 0.97f);
  TriangleSoup sparse;
  for (int i = 0; i < 8; ++i)
    addCube(sparse, glm::vec3(float(i & 1), float((i >> 1) & 1), float(i >> 2)) * 0.9f, 0.1f);
  const PointHierarchy g = PointHierarchy::build(sparse, 0.05f, 1);
  const std::vector<PointHierarchy::Coverage> d = g.nodeCoverage(g.nodeRects(), 256);
  EXPECT_LT(d[0].fraction, 0.3f);
  EXPECT_GT(d[0].fraction, 0.0f);
  for (size_t i = 0; i < d.size(); ++i) {
    EXPECT_GE(d[i].fraction, 0.0f);
    EXPECT_LE(d[i].fraction, 1.0f);
    if (g.nodes()[i].leaf(uint32_t(i))) {
      EXPECT_EQ(d[i].fraction, 1.0f);
    }
  }
}

TEST(MicroHierarchy, RefitFollowsMovedVertices) {
  const TriangleSoup soup = testSoup();
  PointHierarchy h = PointHierarchy::build(soup, 0.1f, 16);
  TriangleSoup moved = soup;
  const float c = std::cos(0.7f), s = std::sin(0.7f);
  for (glm::vec3& p : moved.positions) p = glm::vec3(c * p.x - s * p.y, s * p.x + c * p.y, p.z * 1.5f) + glm::vec3(3, -2, 1);
  h.refit(moved);
  // Same sub-triangles, now on the moved triangles (edges may now exceed the leaf size: z was stretched).
  expectInvariants(h, moved, 0.1f * 1.5f);
  // The leaf centres moved rigidly in x, y (rotation + translation) and stretched in z.
  const PointHierarchy before = PointHierarchy::build(soup, 0.1f, 16);
  for (uint32_t i = 0; i < h.nodes().size(); ++i) {
    if (!h.nodes()[i].leaf(i)) continue;
    const glm::vec3 p = before.nodes()[i].center;
    const glm::vec3 expected = glm::vec3(c * p.x - s * p.y, s * p.x + c * p.y, p.z * 1.5f) + glm::vec3(3, -2, 1);
    ASSERT_LE(glm::length(h.nodes()[i].center - expected), 1e-5f) << "leaf node " << i;
  }
}

// Nearest hit of the ray y + t·dir with the soup's triangles (Möller–Trumbore): distance (INFINITY when none) and
// the hit triangle's unit normal.
std::pair<float, glm::vec3> rayCast(const TriangleSoup& s, glm::vec3 y, glm::vec3 dir) {
  float best = INFINITY;
  glm::vec3 normal(0.0f);
  for (size_t t = 0; t < s.triangleCount(); ++t) {
    const glm::vec3 a = s.positions[s.indices[3 * t]], b = s.positions[s.indices[3 * t + 1]],
                    c = s.positions[s.indices[3 * t + 2]];
    const glm::vec3 e1 = b - a, e2 = c - a, p = glm::cross(dir, e2);
    const float det = glm::dot(e1, p);
    if (std::abs(det) < 1e-12f) continue;
    const glm::vec3 q = y - a;
    const float u = glm::dot(q, p) / det;
    const glm::vec3 r = glm::cross(q, e1);
    const float v = glm::dot(dir, r) / det;
    const float d = glm::dot(e2, r) / det;
    if (u >= 0 && v >= 0 && u + v <= 1 && d > 1e-6f && d < best) {
      best = d;
      normal = glm::normalize(glm::cross(e1, e2));
    }
  }
  return {best, normal};
}

// The splat of the hierarchy against a ray cast through every texel centre: the same texels covered away from
// silhouettes (where a cut node's disc or sphere reaches past its surfaces) and the same depth within what a texel
// spans, away from edges in depth.
TEST(MicroTraversal, SplatMatchesARayCastOfTheTriangles) {
  TriangleSoup soup;
  addQuad(soup, {-1, -1, 0}, {2, 0, 0}, {0, 2, 0});          // floor
  addQuad(soup, {-1, 1, 0}, {2, 0, 0}, {0, 0, 1.5f});        // back wall
  addQuad(soup, {-0.2f, -0.1f, 0.3f}, {0.3f, 0, 0}, {0, 0.25f, 0.1f});  // a floating card
  const PointHierarchy h = PointHierarchy::build(soup, 0.02f, 32);
  const float far = 4.0f;
  const int tile = 32;
  struct Case {
    glm::vec3 y, n;
  };
  // Above the floor facing up and tilted toward the wall; in the air; on the wall (its own plane is not splatted).
  for (const Case& vc : {Case{{0.0f, -0.8f, 0.05f}, glm::normalize(glm::vec3(0, 0.3f, 1))},
                         Case{{0.3f, -0.5f, 0.7f}, glm::normalize(glm::vec3(-0.4f, 1, -0.2f))},
                         Case{{-0.5f, 1.0f, 0.6f}, {0, -1, 0}}}) {
    for (float cut : {0.5f, 1.0f, 2.0f}) {
      std::vector<float> depth(size_t(tile) * tile, float(ML_ISM_EMPTY_DEPTH));
      micro::TraversalStats stats;
      micro::splatVpl(h, vc.y, vc.n, tile, far, cut, depth, &stats);
      const micro::Frame f = micro::frameOf(vc.n);
      // The reference: the nearest hit through every texel centre (1 = nothing), and the tolerance of its depth.
      std::vector<float> ref(depth.size(), 1.0f), tolerance(depth.size(), 0.0f);
      for (int ty = 0; ty < tile; ++ty)
        for (int tx = 0; tx < tile; ++tx) {
          const glm::vec2 uv = (glm::vec2(tx, ty) + 0.5f) / float(tile) * 2.0f - 1.0f;
          if (glm::dot(uv, uv) > 1.0f) continue;
          const glm::vec3 local = micro::fromParaboloid(uv);
          const glm::vec3 dir = local.x * f.t + local.y * f.b + local.z * f.n;
          const auto [hit, normal] = rayCast(soup, vc.y, dir);
          if (!std::isfinite(hit)) continue;
          const size_t k = size_t(ty) * tile + tx;
          ref[k] = std::min(hit / far, 1.0f);
          // A texel spans footprint / |cos| of depth on a surface seen at an angle; a cut node's centre lies
          // anywhere in it: two such spans.
          const float slope = 1.0f / std::max(std::abs(glm::dot(dir, normal)), 0.1f);
          tolerance[k] = 2.0f * micro::footprint(hit, uv, tile) * slope;
        }
      int inside = 0, same = 0, depthOk = 0, both = 0;
      for (int ty = 1; ty + 1 < tile; ++ty)
        for (int tx = 1; tx + 1 < tile; ++tx) {
          const glm::vec2 uv = (glm::vec2(tx, ty) + 0.5f) / float(tile) * 2.0f - 1.0f;
          if (glm::dot(uv, uv) > 0.95f) continue;  // the rim: grazing, a texel spans the horizon
          const size_t k = size_t(ty) * tile + tx;
          // Away from silhouettes: the reference's coverage is the same over the texel's 3×3 neighbourhood.
          bool border = false, step = false;
          for (int dy = -1; dy <= 1; ++dy)
            for (int dx = -1; dx <= 1; ++dx) {
              const float other = ref[size_t(ty + dy) * tile + size_t(tx + dx)];
              border |= (other < 1.0f) != (ref[k] < 1.0f);
              step |= std::abs(other - ref[k]) * far > tolerance[k];  // an edge in depth (one surface before another)
            }
          if (border) continue;
          ++inside;
          const bool coveredRef = ref[k] < 1.0f, covered = depth[k] < 1.0f;
          same += coveredRef == covered;
          if (coveredRef && covered && !step) {
            ++both;
            const bool ok = std::abs(depth[k] - ref[k]) * far <= tolerance[k] + 1e-3f;
            depthOk += ok;
            if (!ok && std::getenv("ML_MICRO_PRINT"))
              std::printf("  texel %d %d: micro %.4f ray %.4f tolerance %.4f m\n", tx, ty, depth[k] * far, ref[k] * far,
                          tolerance[k]);
          }
        }
      SCOPED_TRACE(testing::Message() << "VPL at (" << vc.y.x << ", " << vc.y.y << ", " << vc.y.z << "), cut " << cut);
      EXPECT_GE(double(same) / inside, 0.995) << same << " of " << inside;
      EXPECT_GE(both, 40) << "texels to compare depths on";
      EXPECT_GE(double(depthOk) / both, 0.99) << depthOk << " of " << both;
      std::printf("cut %.1f: %ld nodes visited of %zu, %ld cut nodes and %ld leaves splatted\n", cut, stats.visited,
                  h.nodes().size(), stats.innerSplats, stats.leafSplats);
      // A cut is smaller than the leaves: the hierarchy pays off.
      if (cut >= 1.0f) {
        EXPECT_LT(stats.visited, long(h.nodes().size()) / 3);
      }
      EXPECT_GT(stats.innerSplats, 0);
    }
  }
  // Everything below the VPL's surface: an empty map.
  std::vector<float> depth(size_t(tile) * tile, float(ML_ISM_EMPTY_DEPTH));
  micro::splatVpl(h, {0, 0, 2.0f}, {0, 0, 1}, tile, far, 1.0f, depth);
  for (float d : depth) ASSERT_EQ(d, float(ML_ISM_EMPTY_DEPTH));
}

}  // namespace
}  // namespace ml
