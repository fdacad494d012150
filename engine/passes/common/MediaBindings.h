#pragma once
// What a pass that sees the medium binds (direct, rsm, media_single: glsl/common/media_light.glsl): the medium's
// block and grid textures from media_grid and the AVSM array from avsm, when the frame has them, and the uniforms
// that say which transmittance to use. With no medium it binds nothing and sets ML_MEDIA_TRANSMITTANCE_NONE.
#include "gl/Program.h"
#include "passes/Pass.h"
#include "passes/PassDescriptor.h"
#include "shared/Bindings.h"
#include "shared/Media.h"

namespace ml {

// The optional inputs a pass lists to read the medium (and its AVSM when media.transmittance = avsm).
inline std::vector<InputDesc> mediumInputs() {
  InputDesc avsm{"avsm.nodes", ResourceKind::Texture2DArray, true};
  avsm.when = [](const Settings& s) { return s.getEnum("media.transmittance") == "avsm"; };
  return {{"media_grid.block", ResourceKind::Buffer, true},
          {"media_grid.density", ResourceKind::Texture3D, true},
          {"media_grid.majorant", ResourceKind::Texture3D, true},
          avsm};
}

// The medium's grid alone (block and density with its mips), optional: what the VPL gathers read for the VPLs'
// transmittance rays (glsl/common/media.glsl coarseTransmittance).
inline std::vector<InputDesc> mediumGridInputs() {
  return {{"media_grid.block", ResourceKind::Buffer, true},
          {"media_grid.density", ResourceKind::Texture3D, true},
          {"media_grid.majorant", ResourceKind::Texture3D, true}};
}

// Binds the grid when the frame has one and sets uMediumPresent and uCoarseLod (the VPL-to-receiver
// transmittance through media.coarse_level); returns whether it did.
inline bool bindMediumGrid(const FrameContext& c, gl::Program& program) {
  const bool present = c.resources.hasBuffer("media_grid.block");
  if (present) {
    c.resources.getBuffer("media_grid.block").bindUniform(ML_BINDING_MEDIUM);
    c.resources.get("media_grid.density").bind(ML_UNIT_MEDIA_DENSITY);
    c.resources.get("media_grid.majorant").bind(ML_UNIT_MEDIA_MAJORANT);
  }
  program.set("uMediumPresent", present ? 1 : 0);
  program.set("uCoarseLod", float(c.settings.getInt("media.coarse_level")));
  return present;
}

// The atlas a VPL gather reads with media.vpl_transmittance = atlas (optional: no medium, no atlas).
inline std::vector<InputDesc> vplTransmittanceInputs() {
  std::vector<InputDesc> out;
  for (const char* name : {"vpl_transmittance.a", "vpl_transmittance.b"}) {
    InputDesc in{name, ResourceKind::Texture2D, true};
    in.when = [](const Settings& s) { return s.getEnum("media.vpl_transmittance") == "atlas"; };
    out.push_back(in);
  }
  return out;
}

// The grid (bindMediumGrid) and how the VPL gathers see the medium between VPL and receiver: sets
// uVplTransmittance (ML_VPL_TRANSMITTANCE_*) and, for the atlas, binds it and sets uVtTile, uVtColumns.
inline void bindVplTransmittance(const FrameContext& c, gl::Program& program) {
  int mode = ML_VPL_TRANSMITTANCE_NONE;
  if (bindMediumGrid(c, program)) {
    mode = ML_VPL_TRANSMITTANCE_MARCH;
    if (c.settings.getEnum("media.vpl_transmittance") == "atlas" && c.resources.has("vpl_transmittance.a")) {
      const gl::Texture& a = c.resources.get("vpl_transmittance.a");
      a.bind(ML_UNIT_VPL_TRANSMITTANCE_A);
      c.resources.get("vpl_transmittance.b").bind(ML_UNIT_VPL_TRANSMITTANCE_B);
      const int tile = c.settings.getInt("media.vpl_transmittance_tile");
      program.set("uVtTile", tile);
      program.set("uVtColumns", a.width() / tile);
      mode = ML_VPL_TRANSMITTANCE_ATLAS;
    }
  }
  program.set("uVplTransmittance", mode);
}

// Binds what is there and sets uMediumTransmittance, uAvsmNodes, uLightMarchStep on `program`; returns the mode.
inline int bindMedium(const FrameContext& c, gl::Program& program) {
  int mode = ML_MEDIA_TRANSMITTANCE_NONE;
  if (c.resources.hasBuffer("media_grid.block")) {
    c.resources.getBuffer("media_grid.block").bindUniform(ML_BINDING_MEDIUM);
    c.resources.get("media_grid.density").bind(ML_UNIT_MEDIA_DENSITY);
    c.resources.get("media_grid.majorant").bind(ML_UNIT_MEDIA_MAJORANT);
    const bool avsm = c.settings.getEnum("media.transmittance") == "avsm" && c.resources.has("avsm.nodes");
    if (avsm) c.resources.get("avsm.nodes").bind(ML_UNIT_AVSM);
    mode = avsm ? ML_MEDIA_TRANSMITTANCE_AVSM : ML_MEDIA_TRANSMITTANCE_RAYMARCH;
  }
  program.set("uMediumTransmittance", mode);
  program.set("uAvsmNodes", c.settings.getInt("avsm.nodes"));
  program.set("uLightMarchStep", c.settings.getFloat("media.shadow_step"));
  return mode;
}

}  // namespace ml
