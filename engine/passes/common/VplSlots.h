#pragma once
// How many slots of the VPL list (shared/Vpl.h) a frame uses: vpl_sample.count surface VPLs from the RSMs and, when
// the scene has a medium and media_vpl.enabled, two slots per walk VPL (vpl_sample.media_count of them). The
// shadow passes (ism, shadow_exact), the gathers and the overlay cover every slot.
#include <algorithm>

#include "core/Properties.h"
#include "passes/common/Predicates.h"
#include "scene/Scene.h"
#include "shared/Vpl.h"

namespace ml {

// Random walks through the medium make VPLs (vpl_sample) and the medium gathers them (media_vpl).
inline bool mediaVplsEnabled(const Scene& scene, const Settings& settings) {
  return indirectLightEnabled(scene, settings) && !scene.media.empty() && settings.getBool("media_vpl.enabled");
}

// vpl_sample.media_count resolved: −1 (auto) is half of vpl_sample.count; 0 without media VPLs.
inline int mediaVplCount(const Scene& scene, const Settings& settings) {
  if (!mediaVplsEnabled(scene, settings)) return 0;
  const int n = settings.getInt("vpl_sample.media_count");
  return std::min(n < 0 ? std::max(settings.getInt("vpl_sample.count") / 2, 1) : n, ML_MAX_MEDIA_VPLS);
}

inline int vplSlots(const Scene& scene, const Settings& settings) {
  return settings.getInt("vpl_sample.count") + 2 * mediaVplCount(scene, settings);
}

}  // namespace ml
