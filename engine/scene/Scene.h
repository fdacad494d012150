#pragma once
// The scene model after loading: everything in world space, metres, linear Rec.709 RGB.
// Objects (quads, boxes, spheres, glTF files) are flattened into world-space triangle meshes at load time so that
// every consumer (G-buffer, shadow maps, RSM, exporters) sees exactly the same triangles. An animated object's
// meshes also keep their object-space vertices; scene/ScenePose.h places them (and the animated lights, camera
// and media) at a time, and the GPU draws them through their object's current transform.
#include <cstdint>
#include <filesystem>
#include <string>
#include <vector>

#include <glm/glm.hpp>

#include "core/Properties.h"
#include "scene/Animation.h"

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
  int object = -1;                   // index into Scene::objects
  // Object space, only for meshes of animated objects (positions/normals are then the current placement).
  std::vector<glm::vec3> objectPositions, objectNormals;
};

// One entry of the scene's "objects": the meshes it made and, when animated, its transform over time.
struct SceneObject {
  std::string name;
  std::string jsonPath;  // "/objects/<i>", for messages
  size_t firstMesh = 0, meshCount = 0;
  std::optional<TransformTrack> animation;
  glm::mat4 current{1.0f};  // animated: object -> world at the posed time; static: identity (meshes are baked)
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

// A density grid as the renderer uses it: dense, x fastest, the grid's active bounding box plus one voxel of zero
// padding on every side (so that trilinear interpolation fades to the background at the box's faces, as OpenVDB's
// does). Voxel (i, j, k) is centred at index coordinate `indexOrigin + (i, j, k)`; `indexToWorld` takes index
// coordinates to world space (the VDB's own transform, then the medium's object transform).
// The brightest light intensity (W/sr) and emitted radiance a scene may give: the frame computes in 32-bit floats
// (largest 3.4e38), and a radiance is an intensity times a geometry term (up to 1/d² unclamped), so 1e30 leaves a
// factor of 3e8 before anything overflows to Inf (and Inf − Inf to NaN in the residual).
inline constexpr double kMaxLightValue = 1e30;

struct DensityGrid {
  glm::ivec3 size{0};
  std::vector<float> values;
  glm::ivec3 indexOrigin{0};
  glm::mat4 indexToWorld{1.0f};
  float maxValue = 0.0f;
  size_t activeVoxels = 0;
  // World -> texture coordinates of a 3D texture of `size` texels (texel centres at (i + 0.5) / size).
  glm::mat4 worldToUvw() const;
  float at(int i, int j, int k) const { return values[(size_t(k) * size.y + j) * size.x + i]; }
};

// A heterogeneous participating medium (engine/README.md, Formulas): σ_t(x) = sigmaTScale · density(x) in 1/m,
// σ_s = albedo · σ_t, Henyey–Greenstein phase with anisotropy g.
struct Medium {
  std::string name;
  std::filesystem::path vdb;
  std::string gridName;
  float sigmaTScale = 1.0f;
  glm::vec3 albedo{0.8f};
  float g = 0.0f;
  DensityGrid grid;
  // Animated media: grid.indexToWorld = transform(t) · gridToObject (the VDB's own index-to-object transform).
  glm::mat4 gridToObject{1.0f};
  std::optional<TransformTrack> animation;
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
  std::vector<Medium> media;
  Settings render;  // the scene's "render" block, validated against the registry
  std::vector<SceneObject> objects;           // parallel to the JSON's "objects"
  std::vector<LightAnimation> lightAnimations;  // parallel to lights
  CameraAnimation cameraAnimation;
  Camera baseCamera;            // the camera as written (camera = it posed at the current time)
  std::vector<SpotLight> baseLights;
  double duration = 0.0;        // s, the top-level "duration" (0: none given)
  uint64_t geometryVersion = 0;  // grows whenever a mesh moves (passes that cache geometry compare it)
  // Bounds over the whole animation (animated objects sampled over their keys), so depth ranges and the scene
  // diameter do not change from frame to frame.
  Aabb animatedBounds;

  explicit Scene(const PropertyRegistry& registry) : render(registry) {}
  Aabb bounds() const;
  size_t triangleCount() const;
  bool hasEmission() const;
  bool animated() const;
};

}  // namespace ml
