#pragma once
// The scene model after loading: everything in world space, metres, linear Rec.709 RGB.
// Objects (quads, boxes, spheres, glTF files) are flattened into world-space triangle meshes at load time so that
// every consumer (G-buffer, shadow maps, RSM, exporters) sees exactly the same triangles.
#include <cstdint>
#include <filesystem>
#include <string>
#include <vector>

#include <glm/glm.hpp>

#include "core/Properties.h"

namespace ml {

struct Texture {
  std::string name;  // where it came from, for messages
  int width = 0, height = 0;
  std::vector<uint8_t> rgba8;  // row 0 is the top row (image order), 4 bytes a texel
  bool srgb = true;            // base colour textures are sRGB-encoded (glTF)
};

struct Material {
  std::string name;
  glm::vec3 albedo{0.8f};     // diffuse reflectance, linear RGB, each in [0, 1]
  glm::vec3 emission{0.0f};   // emitted radiance, W/(m^2 sr), linear RGB
  int albedoTexture = -1;     // index into Scene::textures, multiplied with albedo; -1: none
};

struct Mesh {
  std::string name;                 // "objects/3" or "objects/2/gltf/<mesh name>/<primitive>"
  std::vector<glm::vec3> positions;  // world space
  std::vector<glm::vec3> normals;    // world space, unit length, one per position
  std::vector<glm::vec2> uvs;        // one per position (zeros when the source has none)
  std::vector<uint32_t> indices;     // triangles, counter-clockwise seen from the side the normal points to
  int material = 0;                  // index into Scene::materials
};

struct Camera {
  glm::vec3 position{0.0f, 1.0f, 3.9f};
  glm::vec3 target{0.0f, 1.0f, 0.0f};
  glm::vec3 up{0.0f, 1.0f, 0.0f};
  float fovYDeg = 40.0f;  // vertical field of view, degrees
};

struct SpotLight {
  std::string name;
  glm::vec3 position{0.0f};
  glm::vec3 direction{0.0f, -1.0f, 0.0f};  // unit length
  glm::vec3 intensity{1.0f};               // W/sr on the axis, RGB
  float cutoffAngleDeg = 30.0f;            // intensity is 0 beyond this angle from the axis
  float beamWidthDeg = 20.0f;              // full intensity within this angle; linear in angle in between
};

struct Aabb {
  glm::vec3 lo{1e30f}, hi{-1e30f};
  void extend(const glm::vec3& p) { lo = glm::min(lo, p); hi = glm::max(hi, p); }
  bool empty() const { return lo.x > hi.x; }
  glm::vec3 center() const { return 0.5f * (lo + hi); }
  float radius() const { return empty() ? 0.0f : 0.5f * glm::length(hi - lo); }
};

struct Scene {
  std::filesystem::path file;  // the scene JSON this came from
  Camera camera;
  std::vector<Texture> textures;
  std::vector<Material> materials;
  std::vector<Mesh> meshes;
  std::vector<SpotLight> lights;
  Settings render;  // the scene's "render" block, validated against the registry

  explicit Scene(const PropertyRegistry& registry) : render(registry) {}
  Aabb bounds() const;
  size_t triangleCount() const;
  bool hasEmission() const;
};

}  // namespace ml
