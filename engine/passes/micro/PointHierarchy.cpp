#include "passes/micro/PointHierarchy.h"

#include "shared/Micro.h"

#include <algorithm>
#include <cmath>
#include <numeric>

namespace ml {

namespace {

struct Corners {
  glm::vec3 p[3];
};

Corners worldCorners(const TriangleSoup& soup, const MicroLeafSource& s) {
  const glm::vec3 a = soup.positions[soup.indices[3 * s.triangle]];
  const glm::vec3 b = soup.positions[soup.indices[3 * s.triangle + 1]];
  const glm::vec3 c = soup.positions[soup.indices[3 * s.triangle + 2]];
  Corners r;
  for (int k = 0; k < 3; ++k) {
    const glm::vec2 uv = s.corners[k];
    r.p[k] = (1.0f - uv.x - uv.y) * a + uv.x * b + uv.y * c;
  }
  return r;
}

// The leaf sphere of a sub-triangle: its centroid and the largest corner distance.
MicroNode leafSphere(const Corners& k) {
  MicroNode n;
  n.center = (k.p[0] + k.p[1] + k.p[2]) / 3.0f;
  for (int i = 0; i < 3; ++i) n.radius = std::max(n.radius, glm::length(k.p[i] - n.center));
  return n;
}

// Smallest sphere holding spheres a and b.
void enclose(const MicroNode& a, const MicroNode& b, MicroNode& out) {
  const glm::vec3 d = b.center - a.center;
  const float dist = glm::length(d);
  if (dist + b.radius <= a.radius) {
    out.center = a.center;
    out.radius = a.radius;
  } else if (dist + a.radius <= b.radius) {
    out.center = b.center;
    out.radius = b.radius;
  } else {
    const float r = 0.5f * (dist + a.radius + b.radius);
    out.center = a.center + d * ((r - a.radius) / dist);
    // Float rounding: grow until both children are inside.
    out.radius = std::max({r, glm::length(a.center - out.center) + a.radius, glm::length(b.center - out.center) + b.radius});
  }
}

int subdivisions(const TriangleSoup& soup, size_t t, float h) {
  const glm::vec3 a = soup.positions[soup.indices[3 * t]], b = soup.positions[soup.indices[3 * t + 1]],
                  c = soup.positions[soup.indices[3 * t + 2]];
  const float e = std::max({glm::length(b - a), glm::length(c - b), glm::length(a - c)});
  if (!(h > 0.0f)) return 1;
  return std::max(1, int(std::ceil(std::min(e / h, 4096.0f))));
}

bool degenerate(const TriangleSoup& soup, size_t t) {
  const glm::vec3 a = soup.positions[soup.indices[3 * t]], b = soup.positions[soup.indices[3 * t + 1]],
                  c = soup.positions[soup.indices[3 * t + 2]];
  const float area = glm::length(glm::cross(b - a, c - a));
  return !(area > 0.0f) || !std::isfinite(area);
}

}  // namespace

PointHierarchy PointHierarchy::build(const TriangleSoup& soup, float leafSize, int frontierSize) {
  PointHierarchy h;
  const size_t triangles = soup.triangleCount();
  float size = leafSize;
  // Leaf size: as asked, or larger until the leaves fit.
  for (int attempt = 0; attempt < 64; ++attempt) {
    size_t total = 0;
    for (size_t t = 0; t < triangles; ++t) {
      if (degenerate(soup, t)) continue;
      const size_t m = size_t(subdivisions(soup, t, size));
      total += m * m;
    }
    if (total <= kMaxMicroLeaves) break;
    size *= std::sqrt(float(double(total) / double(kMaxMicroLeaves))) * 1.01f;
  }
  h.mLeafSize = size;

  std::vector<MicroLeafSource> sources;
  for (size_t t = 0; t < triangles; ++t) {
    if (degenerate(soup, t)) continue;
    const int m = subdivisions(soup, t, size);
    const float s = 1.0f / float(m);
    for (int i = 0; i < m; ++i)
      for (int j = 0; i + j < m; ++j) {
        MicroLeafSource up{uint32_t(t), {{i * s, j * s}, {(i + 1) * s, j * s}, {i * s, (j + 1) * s}}};
        sources.push_back(up);
        if (i + j < m - 1) {
          MicroLeafSource down{uint32_t(t), {{(i + 1) * s, j * s}, {(i + 1) * s, (j + 1) * s}, {i * s, (j + 1) * s}}};
          sources.push_back(down);
        }
      }
  }
  if (sources.empty()) return h;

  std::vector<MicroNode> leaves(sources.size());
  for (size_t k = 0; k < sources.size(); ++k) leaves[k] = leafSphere(worldCorners(soup, sources[k]));

  // Depth-first build by median splits of the leaf centres along the widest axis of their bounds.
  std::vector<uint32_t> order(sources.size());
  std::iota(order.begin(), order.end(), 0u);
  h.mNodes.reserve(2 * sources.size());
  h.mSources.reserve(sources.size());
  h.mLeafNode.reserve(sources.size());
  int frontierDepth = 0;
  while ((1 << frontierDepth) < std::max(1, frontierSize)) ++frontierDepth;
  // Explicit recursion: a node is appended, then its left subtree, then its right; skip set when the subtree ends.
  struct Frame {
    size_t begin, end, mid;
    uint32_t node;
    int depth, stage;
  };
  std::vector<Frame> stack;
  stack.push_back({0, order.size(), 0, 0, 0, 0});
  while (!stack.empty()) {
    Frame& f = stack.back();
    if (f.stage == 0) {
      f.node = uint32_t(h.mNodes.size());
      h.mNodes.emplace_back();
      if (f.depth == frontierDepth || f.end - f.begin == 1) h.mFrontier.push_back(f.node);
      if (f.end - f.begin == 1) {
        const uint32_t k = order[f.begin];
        MicroNode leaf = leaves[k];
        leaf.skip = f.node + 1;
        leaf.leafIndex = uint32_t(h.mSources.size());
        h.mNodes[f.node] = leaf;
        const Corners corners = worldCorners(soup, sources[k]);
        for (const glm::vec3& p : corners.p) h.mTriangles.emplace_back(p, 0.0f);
        h.mSources.push_back(sources[k]);
        h.mLeafNode.push_back(f.node);
        stack.pop_back();
        continue;
      }
      glm::vec3 lo(INFINITY), hi(-INFINITY);
      for (size_t i = f.begin; i < f.end; ++i) {
        lo = glm::min(lo, leaves[order[i]].center);
        hi = glm::max(hi, leaves[order[i]].center);
      }
      const glm::vec3 ext = hi - lo;
      const int axis = ext.x >= ext.y && ext.x >= ext.z ? 0 : ext.y >= ext.z ? 1 : 2;
      f.mid = f.begin + (f.end - f.begin) / 2;
      std::nth_element(order.begin() + long(f.begin), order.begin() + long(f.mid), order.begin() + long(f.end),
                       [&](uint32_t a, uint32_t b) { return leaves[a].center[axis] < leaves[b].center[axis]; });
      f.stage = 1;
      const Frame child{f.begin, f.mid, 0, 0, f.depth + 1, 0};
      stack.push_back(child);
    } else if (f.stage == 1) {
      f.stage = 2;
      const Frame child{f.mid, f.end, 0, 0, f.depth + 1, 0};
      stack.push_back(child);
    } else {
      h.mNodes[f.node].skip = uint32_t(h.mNodes.size());
      stack.pop_back();
    }
  }
  // A frontier node at depth frontierDepth hides any deeper leaf that was also pushed: keep only the outermost.
  std::vector<uint32_t> frontier;
  uint32_t coveredUntil = 0;
  std::sort(h.mFrontier.begin(), h.mFrontier.end());
  for (uint32_t r : h.mFrontier) {
    if (r < coveredUntil) continue;
    frontier.push_back(r);
    coveredUntil = h.mNodes[r].skip;
  }
  h.mFrontier = std::move(frontier);
  h.fitBounds();
  return h;
}

uint32_t packOctahedral(const glm::vec3& v) {
  const float l1 = std::abs(v.x) + std::abs(v.y) + std::abs(v.z);
  glm::vec2 e = l1 > 0.0f && std::isfinite(l1) ? glm::vec2(v.x, v.y) / l1 : glm::vec2(0.0f);
  if (l1 > 0.0f && v.z < 0.0f)
    e = (1.0f - glm::abs(glm::vec2(e.y, e.x))) * glm::vec2(e.x >= 0.0f ? 1.0f : -1.0f, e.y >= 0.0f ? 1.0f : -1.0f);
  auto snorm = [](float f) { return uint32_t(uint16_t(int16_t(std::round(std::clamp(f, -1.0f, 1.0f) * 32767.0f)))); };
  return snorm(e.x) | (snorm(e.y) << 16);
}

glm::vec3 unpackOctahedral(uint32_t bits) {
  auto snorm = [](uint32_t u) { return std::clamp(float(int16_t(uint16_t(u & 0xFFFFu))) / 32767.0f, -1.0f, 1.0f); };
  const glm::vec2 e(snorm(bits), snorm(bits >> 16));
  glm::vec3 v(e.x, e.y, 1.0f - std::abs(e.x) - std::abs(e.y));
  const float t = std::max(-v.z, 0.0f);
  v.x += v.x >= 0.0f ? -t : t;
  v.y += v.y >= 0.0f ? -t : t;
  return glm::normalize(v);
}

void PointHierarchy::fitBounds() {
  // Area vectors (Σ of the sub-triangles' cross / 2), so the mean normal weighs surfaces by their area.
  std::vector<glm::vec3> area(mNodes.size(), glm::vec3(0.0f));
  // Children follow their parent in depth-first order: walking backwards fits every child before its parent.
  for (size_t i = mNodes.size(); i-- > 0;) {
    MicroNode& n = mNodes[i];
    if (n.leaf(uint32_t(i))) {
      const glm::vec3 a(mTriangles[3 * size_t(n.leafIndex)]), b(mTriangles[3 * size_t(n.leafIndex) + 1]),
          c(mTriangles[3 * size_t(n.leafIndex) + 2]);
      area[i] = 0.5f * glm::cross(b - a, c - a);
      n.normal = packOctahedral(area[i]);
      // The slab as the GPU decodes it: the triangle's corners against the unpacked normal.
      const glm::vec3 nu = unpackOctahedral(n.normal);
      n.thickness = 0.0f;
      for (const glm::vec3& p : {a, b, c}) n.thickness = std::max(n.thickness, std::abs(glm::dot(p - n.center, nu)));
      if (!std::isfinite(n.thickness)) n.thickness = n.radius;
      continue;
    }
    const MicroNode& left = mNodes[i + 1];
    const MicroNode& right = mNodes[left.skip];
    const uint32_t skip = n.skip;
    enclose(left, right, n);
    n.leafIndex = kMicroInner;
    n.skip = skip;
    area[i] = area[i + 1] + area[left.skip];
    n.normal = packOctahedral(area[i]);
    const glm::vec3 nu = unpackOctahedral(n.normal);
    // Each child's slab (a cylinder of its radius and thickness about its own plane) projected on this normal.
    n.thickness = 0.0f;
    for (const MicroNode* child : {&left, &right}) {
      const glm::vec3 nc = unpackOctahedral(child->normal);
      const float cosine = std::min(std::abs(glm::dot(nc, nu)), 1.0f);
      const float sine = std::sqrt(std::max(0.0f, 1.0f - cosine * cosine));
      const float extent = std::abs(glm::dot(child->center - n.center, nu)) + child->thickness * cosine +
                           child->radius * sine;
      n.thickness = std::max(n.thickness, extent);
    }
    n.thickness = std::min(n.thickness * 1.0001f + 1e-7f, n.radius);
  }
}

std::vector<glm::vec3> PointHierarchy::nodeMeans(const std::vector<glm::vec3>& perTriangle) const {
  // A subtree is the node range [i, skip): prefix sums over the nodes of (area, area × value) of the leaves.
  std::vector<double> area(mNodes.size() + 1, 0.0);
  std::vector<glm::dvec3> weighted(mNodes.size() + 1, glm::dvec3(0.0));
  for (size_t i = 0; i < mNodes.size(); ++i) {
    area[i + 1] = area[i];
    weighted[i + 1] = weighted[i];
    const MicroNode& n = mNodes[i];
    if (!n.leaf(uint32_t(i))) continue;
    const glm::dvec3 a(mTriangles[3 * size_t(n.leafIndex)]), b(mTriangles[3 * size_t(n.leafIndex) + 1]),
        c(mTriangles[3 * size_t(n.leafIndex) + 2]);
    const double s = 0.5 * glm::length(glm::cross(b - a, c - a));
    const uint32_t t = mSources[n.leafIndex].triangle;
    const glm::dvec3 v = t < perTriangle.size() ? glm::dvec3(perTriangle[t]) : glm::dvec3(0.0);
    area[i + 1] += s;
    weighted[i + 1] += s * v;
  }
  std::vector<glm::vec3> means(mNodes.size(), glm::vec3(0.0f));
  for (size_t i = 0; i < mNodes.size(); ++i) {
    const size_t end = mNodes[i].skip;
    const double s = area[end] - area[i];
    if (s > 0.0) {
      means[i] = glm::vec3((weighted[end] - weighted[i]) / s);
    } else if (mNodes[i].leaf(uint32_t(i))) {
      const uint32_t t = mSources[mNodes[i].leafIndex].triangle;
      if (t < perTriangle.size()) means[i] = perTriangle[t];
    }
  }
  return means;
}

std::vector<MicroNodeRect> PointHierarchy::nodeRects() const {
  std::vector<MicroNodeRect> rects(mNodes.size());
  // The extents of node i's leaf corners along (t, b, axis).
  auto extents = [&](size_t i, MicroNodeRect& r) {
    const glm::vec3 b = glm::cross(r.axis, r.tangent);
    r.halfU = r.halfV = r.halfW = 0.0f;
    for (size_t j = i; j < mNodes[i].skip; ++j) {
      if (!mNodes[j].leaf(uint32_t(j))) continue;
      for (int c = 0; c < 3; ++c) {
        const glm::vec3 d = glm::vec3(mTriangles[3 * size_t(mNodes[j].leafIndex) + size_t(c)]) - mNodes[i].center;
        r.halfU = std::max(r.halfU, std::abs(glm::dot(d, r.tangent)));
        r.halfV = std::max(r.halfV, std::abs(glm::dot(d, b)));
        r.halfW = std::max(r.halfW, std::abs(glm::dot(d, r.axis)));
      }
    }
  };
  for (size_t i = 0; i < mNodes.size(); ++i) {
    const MicroNode& node = mNodes[i];
    const glm::vec3 n = unpackOctahedral(node.normal);
    // The subtree's first leaf (depth first: the next nodes down to a leaf): its edges are candidate tangents (a
    // quad's sub-triangles have two edges along its sides), its normal a candidate axis for a thick node's box.
    size_t first = i;
    while (!mNodes[first].leaf(uint32_t(first))) ++first;
    const glm::vec4* tri = &mTriangles[3 * size_t(mNodes[first].leafIndex)];
    const glm::vec3 p0(tri[0]), p1(tri[1]), p2(tri[2]);
    const bool thick = node.thick(uint32_t(i));
    // A thick node's box axis is stored octahedral: its extents are measured about the axis as decoded.
    std::vector<glm::vec3> axes = {thick ? unpackOctahedral(packOctahedral(n)) : n};
    const glm::vec3 leafNormal = glm::cross(p1 - p0, p2 - p0);
    if (thick && glm::dot(leafNormal, leafNormal) > 1e-30f) axes.push_back(unpackOctahedral(packOctahedral(leafNormal)));
    bool found = false;
    for (const glm::vec3& axis : axes) {
      for (int k = 0; k < 4; ++k) {
        glm::vec3 t;
        if (k < 3) {
          const glm::vec3 e = glm::vec3(tri[(k + 1) % 3]) - glm::vec3(tri[k]);
          t = e - axis * glm::dot(e, axis);
        } else {
          // Any direction in the plane.
          t = micro::frameOf(axis).t;
        }
        if (!(glm::dot(t, t) > 1e-24f) || !std::isfinite(glm::dot(t, t))) continue;
        t = glm::normalize(t);
        MicroNodeRect r;
        r.axis = axis;
        if (thick) {
          // The tangent as the GPU decodes it: an angle about the axis, in steps of π/128.
          const micro::Frame f = micro::frameOf(axis);
          float theta = std::atan2(glm::dot(t, f.b), glm::dot(t, f.t));
          if (theta < 0.0f) theta += 3.14159265f;
          r.angle = uint32_t(std::lround(theta / (3.14159265f / 128.0f))) % 128u;
          glm::vec3 bt;
          micro::boxFrame(axis, r.angle, r.tangent, bt);
        } else {
          r.tangent = t;
        }
        extents(i, r);
        const float size = thick ? r.halfU * r.halfV * r.halfW : r.halfU * r.halfV;
        const MicroNodeRect& best = rects[i];
        if (!found || size < (thick ? best.halfU * best.halfV * best.halfW : best.halfU * best.halfV)) rects[i] = r;
        found = true;
      }
    }
  }
  return rects;
}

bool MicroNode::thick(uint32_t index) const { return !leaf(index) && thickness > float(ML_MICRO_FLAT) * radius; }

std::pair<float, uint32_t> PointHierarchy::rayCast(const glm::vec3& o, const glm::vec3& d, uint32_t root,
                                                   float minDistance, bool anyHit) const {
  float best = INFINITY;
  uint32_t hit = 0;
  if (root >= mNodes.size()) return {-1.0f, 0};
  const uint32_t end = mNodes[root].skip;
  for (uint32_t i = root; i < end;) {
    const MicroNode& n = mNodes[i];
    const glm::vec3 oc = n.center - o;
    const float along = glm::dot(oc, d);
    if (glm::dot(oc, oc) - along * along > n.radius * n.radius || along + n.radius < 0.0f ||
        along - n.radius > best) {
      i = n.skip;
      continue;
    }
    if (n.leaf(i)) {
      const glm::vec4* t = &mTriangles[3 * size_t(n.leafIndex)];
      const float dist = micro::rayTriangle(d, glm::vec3(t[0]) - o, glm::vec3(t[1]) - o, glm::vec3(t[2]) - o);
      if (dist > minDistance && dist < best) {
        best = dist;
        hit = i;
        if (anyHit) break;
      }
    }
    ++i;
  }
  return {std::isfinite(best) ? best : -1.0f, hit};
}

std::vector<PointHierarchy::Coverage> PointHierarchy::nodeCoverage(const std::vector<MicroNodeRect>& rects,
                                                                   int rays) const {
  std::vector<Coverage> out(mNodes.size());
  const float golden = 3.14159265f * (3.0f - std::sqrt(5.0f));
  for (size_t k = 0; k < mNodes.size(); ++k) {
    const MicroNode& node = mNodes[k];
    if (!node.thick(uint32_t(k)) || rays <= 0) continue;
    const glm::vec3 n = rects[k].axis;
    const glm::vec3 ru = rects[k].tangent, rv = glm::cross(n, ru);
    const glm::vec3 e(rects[k].halfU, rects[k].halfV, rects[k].halfW);
    int sphereHits = 0, boxHits = 0, leafHits = 0, boxLeafHits = 0;
    for (int i = 0; i < rays; ++i) {
      // Direction i of a Fibonacci sphere; offset across the disc by the R2 sequence.
      const float z = 1.0f - (2.0f * float(i) + 1.0f) / float(rays);
      const float rho = std::sqrt(std::max(0.0f, 1.0f - z * z)), phi = golden * float(i);
      const glm::vec3 d(rho * std::cos(phi), rho * std::sin(phi), z);
      const glm::vec3 a = std::abs(d.x) < 0.9f ? glm::normalize(glm::cross(d, glm::vec3(1, 0, 0)))
                                               : glm::normalize(glm::cross(d, glm::vec3(0, 1, 0)));
      const glm::vec3 b = glm::cross(d, a);
      const float u1 = std::fmod(0.5f + 0.7548776662f * float(i + 1), 1.0f);
      const float u2 = std::fmod(0.5f + 0.5698402910f * float(i + 1), 1.0f);
      const float rr = node.radius * std::sqrt(u1), ang = 2.0f * 3.14159265f * u2;
      const glm::vec3 o = node.center - 2.0f * node.radius * d + rr * (std::cos(ang) * a + std::sin(ang) * b);
      // The box, in its own frame.
      const glm::vec3 ob(glm::dot(o - node.center, ru), glm::dot(o - node.center, rv), glm::dot(o - node.center, n));
      const glm::vec3 db(glm::dot(d, ru), glm::dot(d, rv), glm::dot(d, n));
      const bool inBox = micro::rayBoxEnter(ob, db, e) > 0.0f;  // o lies outside the node's sphere
      // The node's leaves (its subtree).
      const bool hit = rayCast(o, d, uint32_t(k), 0.0f, true).first > 0.0f;
      ++sphereHits;  // every ray through the disc meets the sphere
      leafHits += hit;
      boxHits += inBox;
      boxLeafHits += hit && inBox;
    }
    const float sphere = float(leafHits) / float(std::max(sphereHits, 1));
    const float box = boxHits > 0 ? float(boxLeafHits) / float(boxHits) : 0.0f;
    out[k].box = box > sphere;
    out[k].fraction = std::max(box, sphere);
  }
  return out;
}

void PointHierarchy::refit(const TriangleSoup& moved) {
  for (size_t k = 0; k < mSources.size(); ++k) {
    const uint32_t index = mLeafNode[k];
    const Corners corners = worldCorners(moved, mSources[k]);
    MicroNode leaf = leafSphere(corners);
    leaf.skip = index + 1;
    leaf.leafIndex = uint32_t(k);
    mNodes[index] = leaf;
    for (int c = 0; c < 3; ++c) mTriangles[3 * k + size_t(c)] = glm::vec4(corners.p[c], 0.0f);
  }
  fitBounds();
}

}  // namespace ml
