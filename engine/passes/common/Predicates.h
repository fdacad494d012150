#pragma once
// When the frame needs a pass (the descriptors' `enabled`), for predicates several passes share: "model only
// what the scene needs".
#include "core/Properties.h"
#include "scene/Scene.h"

namespace ml {

// Spot lights in the scene: shadow maps and direct light.
inline bool spotLightsPresent(const Scene& scene, const Settings&) { return !scene.lights.empty(); }
// Emissive surfaces that light the scene as emitter VPLs (emitters pass): emitters.enabled and a material with
// emission used by a mesh (triangles of zero area are skipped when sampling, so they may leave no VPL).
inline bool emittersPresent(const Scene& scene, const Settings& settings) {
  return settings.getBool("emitters.enabled") && scene.hasEmission();
}
// Light from VPLs: spot lights or emitters to start the paths, and vpl_gather.enabled.
inline bool indirectLightEnabled(const Scene& scene, const Settings& settings) {
  return (!scene.lights.empty() || emittersPresent(scene, settings)) && settings.getBool("vpl_gather.enabled");
}
// The spot lights' reflective shadow maps: spot lights and VPLs.
inline bool spotVplsEnabled(const Scene& scene, const Settings& settings) {
  return !scene.lights.empty() && settings.getBool("vpl_gather.enabled");
}

}  // namespace ml
