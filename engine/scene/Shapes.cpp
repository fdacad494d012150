#include "scene/Shapes.h"

#include <array>
#include <cmath>
#include <glm/gtc/matrix_transform.hpp>
#include <map>
#include <numbers>
#include <utility>

namespace ml {

namespace {

// Squared lengths below this are treated as zero: the vector has no usable direction (well above float
// underflow).
constexpr float kMinLength2 = 1e-30f;

bool normalizeSafely(glm::vec3& v) {
  const float len2 = glm::dot(v, v);
  if (!(len2 > kMinLength2) || !std::isfinite(len2)) return false;
  v /= std::sqrt(len2);
  return true;
}

}  // namespace

glm::vec3 faceNormal(const glm::vec3& a, const glm::vec3& b, const glm::vec3& c, const glm::vec3& fallback) {
  glm::vec3 n = glm::cross(b - a, c - a);
  return normalizeSafely(n) ? n : fallback;
}

Mesh makeQuad(glm::vec2 size) {
  const float hx = 0.5f * size.x, hy = 0.5f * size.y;
  Mesh m;
  m.positions = {{-hx, -hy, 0.0f}, {hx, -hy, 0.0f}, {hx, hy, 0.0f}, {-hx, hy, 0.0f}};
  m.normals.assign(4, glm::vec3(0.0f, 0.0f, 1.0f));
  m.uvs = {{0.0f, 0.0f}, {1.0f, 0.0f}, {1.0f, 1.0f}, {0.0f, 1.0f}};
  m.indices = {0, 1, 2, 0, 2, 3};
  return m;
}

Mesh makeBox(glm::vec3 size) {
  const glm::vec3 half = 0.5f * size;
  // Per face: the outward normal and one in-plane axis u; v = n x u makes u x v = n, so (-u-v, +u-v, +u+v,
  // -u+v) runs counter-clockwise around n.
  const std::array<std::pair<glm::vec3, glm::vec3>, 6> faces = {{
      {{1, 0, 0}, {0, 0, -1}},
      {{-1, 0, 0}, {0, 0, 1}},
      {{0, 1, 0}, {1, 0, 0}},
      {{0, -1, 0}, {1, 0, 0}},
      {{0, 0, 1}, {1, 0, 0}},
      {{0, 0, -1}, {-1, 0, 0}},
  }};
  Mesh m;
  for (const auto& [n, u] : faces) {
    const glm::vec3 v = glm::cross(n, u);
    const glm::vec3 c = n * half, du = u * half, dv = v * half;
    const uint32_t base = uint32_t(m.positions.size());
    m.positions.insert(m.positions.end(), {c - du - dv, c + du - dv, c + du + dv, c - du + dv});
    m.normals.insert(m.normals.end(), 4, n);
    m.uvs.insert(m.uvs.end(), {{0.0f, 0.0f}, {1.0f, 0.0f}, {1.0f, 1.0f}, {0.0f, 1.0f}});
    m.indices.insert(m.indices.end(), {base, base + 1, base + 2, base, base + 2, base + 3});
  }
  return m;
}

Mesh makeIcosphere(float radius, int subdivisions, bool inward) {
  const float t = (1.0f + std::sqrt(5.0f)) / 2.0f;
  std::vector<glm::vec3> dirs = {{-1, t, 0},  {1, t, 0},  {-1, -t, 0}, {1, -t, 0}, {0, -1, t},  {0, 1, t},
                                 {0, -1, -t}, {0, 1, -t}, {t, 0, -1},  {t, 0, 1},  {-t, 0, -1}, {-t, 0, 1}};
  for (auto& d : dirs) d = glm::normalize(d);
  std::vector<uint32_t> tris = {0, 11, 5,  0, 5,  1, 0, 1, 7, 0, 7,  10, 0, 10, 11, 1, 5, 9, 5, 11,
                                4, 11, 10, 2, 10, 7, 6, 7, 1, 8, 3,  9,  4, 3,  4,  2, 3, 2, 6, 3,
                                6, 8,  3,  8, 9,  4, 9, 5, 2, 4, 11, 6,  2, 10, 8,  6, 7, 9, 8, 1};
  for (int level = 0; level < subdivisions; ++level) {
    std::map<std::pair<uint32_t, uint32_t>, uint32_t> midpoints;
    auto midpoint = [&](uint32_t a, uint32_t b) {
      const auto key = std::minmax(a, b);
      auto [it, inserted] = midpoints.try_emplace(key, uint32_t(dirs.size()));
      if (inserted) dirs.push_back(glm::normalize(dirs[a] + dirs[b]));
      return it->second;
    };
    std::vector<uint32_t> next;
    next.reserve(tris.size() * 4);
    for (size_t i = 0; i < tris.size(); i += 3) {
      const uint32_t a = tris[i], b = tris[i + 1], c = tris[i + 2];
      const uint32_t ab = midpoint(a, b), bc = midpoint(b, c), ca = midpoint(c, a);
      next.insert(next.end(), {a, ab, ca, b, bc, ab, c, ca, bc, ab, bc, ca});
    }
    tris = std::move(next);
  }
  // Orient every triangle counter-clockwise seen from outside (its centroid direction), whatever the table
  // says.
  for (size_t i = 0; i < tris.size(); i += 3) {
    const glm::vec3 &a = dirs[tris[i]], &b = dirs[tris[i + 1]], &c = dirs[tris[i + 2]];
    const bool outward = glm::dot(glm::cross(b - a, c - a), a + b + c) > 0.0f;
    if (outward == inward) std::swap(tris[i + 1], tris[i + 2]);
  }
  Mesh m;
  m.positions.reserve(dirs.size());
  for (const auto& d : dirs) {
    m.positions.push_back(radius * d);
    m.normals.push_back(inward ? -d : d);
    const float u = 0.5f + std::atan2(d.z, d.x) / (2.0f * std::numbers::pi_v<float>);
    const float v = std::acos(glm::clamp(d.y, -1.0f, 1.0f)) / std::numbers::pi_v<float>;
    m.uvs.emplace_back(u, v);
  }
  m.indices = std::move(tris);
  return m;
}

glm::mat4 composeTransform(const glm::vec3& translate, const glm::vec3& rotateAxis, float rotateDeg,
                           const glm::vec3& scale) {
  glm::mat4 m = glm::translate(glm::mat4(1.0f), translate);
  m = glm::rotate(m, glm::radians(rotateDeg), glm::normalize(rotateAxis));
  return glm::scale(m, scale);
}

void transformMesh(Mesh& mesh, const glm::mat4& m) {
  const glm::mat3 a(m);
  const float det = glm::determinant(a);
  // The cofactor matrix is det * inverse-transpose but stays defined for singular matrices; scaling by
  // sign(det) gives the inverse transpose's directions.
  const glm::mat3 cofactor(glm::cross(a[1], a[2]), glm::cross(a[2], a[0]), glm::cross(a[0], a[1]));
  const float sign = det < 0.0f ? -1.0f : 1.0f;

  for (auto& p : mesh.positions) p = glm::vec3(m * glm::vec4(p, 1.0f));
  if (mesh.normals.size() != mesh.positions.size())
    mesh.normals.assign(mesh.positions.size(), glm::vec3(0.0f));
  std::vector<bool> bad(mesh.normals.size(), false);
  bool anyBad = false;
  for (size_t i = 0; i < mesh.normals.size(); ++i) {
    glm::vec3 n = sign * (cofactor * mesh.normals[i]);
    if (normalizeSafely(n)) {
      mesh.normals[i] = n;
    } else {
      mesh.normals[i] = glm::vec3(0.0f, 0.0f, 1.0f);
      bad[i] = anyBad = true;
    }
  }
  if (det < 0.0f) {
    for (size_t i = 0; i + 2 < mesh.indices.size(); i += 3)
      std::swap(mesh.indices[i + 1], mesh.indices[i + 2]);
  }
  if (anyBad) {
    for (size_t i = 0; i + 2 < mesh.indices.size(); i += 3) {
      const uint32_t* t = &mesh.indices[i];
      const glm::vec3 fn = faceNormal(mesh.positions[t[0]], mesh.positions[t[1]], mesh.positions[t[2]]);
      for (int k = 0; k < 3; ++k) {
        if (bad[t[k]]) {
          mesh.normals[t[k]] = fn;
          bad[t[k]] = false;
        }
      }
    }
  }
}

}  // namespace ml
