#pragma once
// Places an animated scene at a time (README, "Animation"): the camera, the spot lights, the animated objects'
// meshes (world-space vertices from their object-space ones, and SceneObject::current for the GPU) and the media,
// and says what moved since the scene was last posed.
#include "scene/Scene.h"

namespace ml {

// What a frame changes against the frame before it; passes recompute only what depends on it.
struct SceneChanges {
  bool camera = false, lights = false, objects = false, media = false;
  bool sceneMoved() const { return lights || objects || media; }  // anything but the camera
  bool any() const { return camera || sceneMoved(); }
};

Camera cameraAt(const Scene& scene, double t);
SpotLight lightAt(const Scene& scene, size_t light, double t);
TransformValue objectTransformAt(const SceneObject& object, double t);

// Poses `scene` in place at time t (its animated parts; the rest is untouched) and returns what moved: lights,
// objects and media against their previous placement. The camera is the caller's (cameraAt, then overrides).
// Bumps scene.geometryVersion when a mesh moved.
SceneChanges poseScene(Scene& scene, double t);

// Fills scene.animatedBounds: the static meshes' bounds and every animated object's bounds at its keys and at
// 64 times between each pair of keys (slerp can swing a corner outside its keys' boxes).
void computeAnimatedBounds(Scene& scene);

}  // namespace ml
