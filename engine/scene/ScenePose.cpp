#include "scene/ScenePose.h"

#include <glm/gtc/matrix_transform.hpp>

#include "scene/Shapes.h"

namespace ml {

glm::mat4 TransformValue::matrix() const {
  glm::mat4 m = glm::translate(glm::mat4(1.0f), translate) * glm::mat4_cast(rotation);
  return glm::scale(m, scale);
}

glm::vec3 interpolate(const glm::vec3& a, const glm::vec3& b, float f) {
  if (f <= 0.0f) return a;
  if (f >= 1.0f) return b;
  return a + (b - a) * f;
}
float interpolate(float a, float b, float f) {
  if (f <= 0.0f) return a;
  if (f >= 1.0f) return b;
  return a + (b - a) * f;
}
TransformValue interpolate(const TransformValue& a, const TransformValue& b, float f) {
  if (f <= 0.0f) return a;
  if (f >= 1.0f) return b;
  TransformValue r;
  r.translate = interpolate(a.translate, b.translate, f);
  r.scale = interpolate(a.scale, b.scale, f);
  r.rotation = glm::normalize(glm::slerp(a.rotation, glm::dot(a.rotation, b.rotation) < 0.0f ? -b.rotation : b.rotation, f));
  return r;
}

Camera cameraAt(const Scene& scene, double t) {
  Camera c = scene.baseCamera;
  const CameraAnimation& a = scene.cameraAnimation;
  if (a.position) c.position = a.position->at(t);
  if (a.target) c.target = a.target->at(t);
  if (a.fovYDeg) c.fovYDeg = a.fovYDeg->at(t);
  return c;
}

SpotLight lightAt(const Scene& scene, size_t i, double t) {
  SpotLight l = scene.baseLights[i];
  if (i >= scene.lightAnimations.size()) return l;
  const LightAnimation& a = scene.lightAnimations[i];
  if (a.position) l.position = a.position->at(t);
  if (a.intensity) l.intensity = glm::max(a.intensity->at(t), glm::vec3(0.0f));
  glm::vec3 d = l.direction;
  if (a.direction) d = a.direction->at(t);
  else if (a.target) d = a.target->at(t) - l.position;
  else if (a.staticTarget) d = *a.staticTarget - l.position;
  // A direction that interpolates through zero (or a target on the light) keeps the base direction.
  if (glm::length(d) > 1e-12f) l.direction = glm::normalize(d);
  return l;
}

TransformValue objectTransformAt(const SceneObject& object, double t) {
  return object.animation ? object.animation->at(t) : TransformValue{};
}

namespace {
void placeMesh(Mesh& mesh, const glm::mat4& m) {
  mesh.positions = mesh.objectPositions;
  mesh.normals = mesh.objectNormals;
  transformMesh(mesh, m);  // animated transforms never mirror (positive scales), so the winding stays
}
}  // namespace

SceneChanges poseScene(Scene& scene, double t) {
  SceneChanges changes;
  for (size_t i = 0; i < scene.lights.size() && i < scene.baseLights.size(); ++i) {
    if (i >= scene.lightAnimations.size() || !scene.lightAnimations[i].any()) continue;
    const SpotLight l = lightAt(scene, i, t);
    SpotLight& have = scene.lights[i];
    if (l.position != have.position || l.direction != have.direction || l.intensity != have.intensity) {
      changes.lights = true;
      have = l;
    }
  }
  for (SceneObject& o : scene.objects) {
    if (!o.animation) continue;
    const glm::mat4 m = o.animation->at(t).matrix();
    if (m == o.current) continue;
    o.current = m;
    changes.objects = true;
    for (size_t k = o.firstMesh; k < o.firstMesh + o.meshCount; ++k) placeMesh(scene.meshes[k], m);
  }
  if (changes.objects) ++scene.geometryVersion;
  for (Medium& medium : scene.media) {
    if (!medium.animation) continue;
    const glm::mat4 m = medium.animation->at(t).matrix() * medium.gridToObject;
    if (m == medium.grid.indexToWorld) continue;
    medium.grid.indexToWorld = m;
    changes.media = true;
  }
  return changes;
}

void computeAnimatedBounds(Scene& scene) {
  Aabb box;
  for (const Mesh& m : scene.meshes)
    if (m.object < 0 || !scene.objects[size_t(m.object)].animation)
      for (const glm::vec3& p : m.positions) box.extend(p);
  constexpr int kStepsBetweenKeys = 64;
  for (const SceneObject& o : scene.objects) {
    if (!o.animation) continue;
    Aabb local;
    for (size_t k = o.firstMesh; k < o.firstMesh + o.meshCount; ++k)
      for (const glm::vec3& p : scene.meshes[k].objectPositions) local.extend(p);
    if (local.empty()) continue;
    const TransformTrack& track = *o.animation;
    auto add = [&](const glm::mat4& m) {
      for (int c = 0; c < 8; ++c) {
        const glm::vec3 corner((c & 1) ? local.hi.x : local.lo.x, (c & 2) ? local.hi.y : local.lo.y,
                               (c & 4) ? local.hi.z : local.lo.z);
        box.extend(glm::vec3(m * glm::vec4(corner, 1.0f)));
      }
    };
    for (size_t k = 0; k < track.times.size(); ++k) {
      add(track.values[k].matrix());
      if (k + 1 < track.times.size() && track.interpolation == Interpolation::Linear)
        for (int s = 1; s < kStepsBetweenKeys; ++s)
          add(interpolate(track.values[k], track.values[k + 1], float(s) / kStepsBetweenKeys).matrix());
    }
  }
  scene.animatedBounds = box;
}

}  // namespace ml
