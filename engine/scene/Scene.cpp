#include "scene/Scene.h"

namespace ml {

Aabb Scene::bounds() const {
  Aabb box;
  for (const Mesh& m : meshes)
    for (const glm::vec3& p : m.positions) box.extend(p);
  if (!animatedBounds.empty()) {  // an animated scene's bounds cover every placement of its objects
    box.extend(animatedBounds.lo);
    box.extend(animatedBounds.hi);
  }
  return box;
}

size_t Scene::triangleCount() const {
  size_t n = 0;
  for (const Mesh& m : meshes) n += m.indices.size() / 3;
  return n;
}

bool Scene::hasEmission() const {
  // Only materials that some mesh uses count: an unused emissive material lights nothing.
  for (const Mesh& m : meshes) {
    if (m.material < 0 || size_t(m.material) >= materials.size()) continue;
    const glm::vec3& e = materials[size_t(m.material)].emission;
    if (e.x > 0.0f || e.y > 0.0f || e.z > 0.0f) return true;
  }
  return false;
}

bool Scene::animated() const {
  if (cameraAnimation.any()) return true;
  for (const LightAnimation& l : lightAnimations)
    if (l.any()) return true;
  for (const SceneObject& o : objects)
    if (o.animation) return true;
  for (const Medium& m : media)
    if (m.animation) return true;
  return false;
}

}  // namespace ml
