#pragma once
// How many slots of the VPL list (shared/Vpl.h) a frame uses: vpl_sample.count surface VPLs from the RSMs, then
// emitters.count emitter VPLs when the scene has emitters, then, when the scene has a medium, spot lights and
// media_vpl.enabled, two slots per walk VPL (vpl_sample.media_count of them). The
// shadow passes (ism, shadow_exact), the gathers and the overlay cover every slot.
#include <algorithm>

#include "core/Properties.h"
#include "passes/common/Predicates.h"
#include "scene/Scene.h"
#include "shared/Vpl.h"

namespace ml {

// Random walks through the medium make VPLs (vpl_sample) and the medium gathers them (media_vpl).
// The walks start at the spot lights.
inline bool mediaVplsEnabled(const Scene& scene, const Settings& settings) {
  return spotVplsEnabled(scene, settings) && !scene.media.empty() && settings.getBool("media_vpl.enabled");
}

// emitters.count when the frame has emitter VPLs, else 0.
inline int emitterVplCount(const Scene& scene, const Settings& settings) {
  return indirectLightEnabled(scene, settings) && emittersPresent(scene, settings) ? settings.getInt("emitters.count")
                                                                                   : 0;
}
// Where the emitter VPLs start in the list, and where the walk VPLs start.
inline int emitterVplFirst(const Settings& settings) { return settings.getInt("vpl_sample.count"); }
inline int walkVplFirst(const Scene& scene, const Settings& settings) {
  return settings.getInt("vpl_sample.count") + emitterVplCount(scene, settings);
}

// vpl_sample.media_count resolved: −1 (auto) is half of vpl_sample.count; 0 without media VPLs.
inline int mediaVplCount(const Scene& scene, const Settings& settings) {
  if (!mediaVplsEnabled(scene, settings)) return 0;
  const int n = settings.getInt("vpl_sample.media_count");
  return std::min(n < 0 ? std::max(settings.getInt("vpl_sample.count") / 2, 1) : n, ML_MAX_MEDIA_VPLS);
}

inline int vplSlots(const Scene& scene, const Settings& settings) {
  return walkVplFirst(scene, settings) + 2 * mediaVplCount(scene, settings);
}

}  // namespace ml
