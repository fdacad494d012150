#pragma once
// glTF 2.0 (.gltf or .glb, by extension) -> world-space meshes, materials and base colour textures appended
// to a Scene. Uses tinygltf (the system's shared library, which decodes images with stb_image).
#include <filesystem>
#include <glm/glm.hpp>
#include <string>

#include "scene/Scene.h"

namespace ml {

struct GltfLoadOptions {
  glm::mat4 transform{1.0f};  // applied on top of the node hierarchy (the scene object's transform)
  int materialOverride = -1;  // >= 0: every primitive uses this Scene::materials index instead of its own
  std::string namePrefix;     // mesh and material names start with this, e.g. "objects/2"
};

// Traverses the default scene (else scene 0, else every root node), applying node matrices / TRS recursively.
// Only TRIANGLES primitives are loaded; others are skipped with a warning. Normals are flat-computed when
// missing. Throws InputError(file = gltfFile, path = "", message) when the file cannot be read or is
// malformed.
void loadGltf(const std::filesystem::path& gltfFile, const GltfLoadOptions& options, Scene& scene);

}  // namespace ml
