#pragma once
// What a VPL gather binds for glsl/common/vpl_visibility.glsl (vpl_gather, media_vpl, media_compensation): the
// shadow atlas of vpl_gather.visibility and its uniforms.
#include <string>

#include "gl/Program.h"
#include "passes/Pass.h"
#include "passes/PassDescriptor.h"
#include "passes/common/GpuScene.h"
#include "shared/Bindings.h"

namespace ml {

// The inputs a gather lists: the atlas its visibility mode reads.
inline std::vector<InputDesc> vplVisibilityInputs() {
  InputDesc exact{"shadow_exact.atlas"};
  exact.when = [](const Settings& s) { return s.getEnum("vpl_gather.visibility") == "exact"; };
  InputDesc ism{"ism.atlas"};
  ism.when = [](const Settings& s) { return s.getEnum("vpl_gather.visibility") == "ism"; };
  InputDesc micro{"micro.atlas"};
  micro.when = [](const Settings& s) { return s.getEnum("vpl_gather.visibility") == "micro"; };
  return {exact, ism, micro};
}

inline void bindVplVisibility(const FrameContext& c, gl::Program& program) {
  const std::string mode = c.settings.getEnum("vpl_gather.visibility");
  const bool exact = mode == "exact", ism = mode == "ism" || mode == "micro";
  if (exact) {
    const gl::Texture& atlas = c.resources.get("shadow_exact.atlas");
    atlas.bind(ML_UNIT_VPL_SHADOW);
    const int resolution = c.settings.getInt("shadow_exact.resolution");
    program.set("uShadowResolution", resolution);
    program.set("uAtlasColumns", atlas.width() / resolution);
    program.set("uShadowFar", c.gpuScene.diameter());
    program.set("uVplShadowBias", c.settings.getFloat("shadow_exact.bias"));
    program.set("uNormalOffset", c.settings.getFloat("shadow_exact.normal_offset"));
  }
  if (ism) {
    // Paraboloid maps from the ism or the micro pass (one layout, glsl/common/ism.glsl); bias and offset in texel
    // footprints.
    const std::string pass = mode == "micro" ? "micro" : "ism";
    const gl::Texture& atlas = c.resources.get(pass + ".atlas");
    atlas.bind(ML_UNIT_ISM_ATLAS);
    const int tile = c.settings.getInt(pass + ".tile_size");
    program.set("uIsmTile", tile);
    program.set("uIsmColumns", atlas.width() / tile);
    program.set("uIsmFar", c.gpuScene.diameter());
    program.set("uIsmDepthBias", c.settings.getFloat(pass + ".depth_bias"));
    program.set("uIsmNormalOffset", c.settings.getFloat(pass + ".normal_offset"));
  }
  program.set("uVisibility", exact ? 1 : ism ? 2 : 0);
}

}  // namespace ml
