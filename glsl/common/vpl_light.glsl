#pragma once
// How a VPL slot (shared/Vpl.h) emits, and the medium between it and a receiver (engine/README.md, Formulas): a
// surface VPL is a cosine emitter, Φ cos θ / π; a medium VPL emits Φ p(θ) with θ from its path's propagation
// direction, one hemisphere per slot. The transmittance between VPL and receiver marches the density grid's
// mip level uCoarseLod (media.coarse_level) with ML_VPL_TRANSMITTANCE_STEPS samples; 1 without a medium.
#include "common/media.glsl"
#include "common/vpls.glsl"

uniform int uMediumPresent;     // 1: media_grid is bound
uniform float uCoarseLod;       // mip level of the VPLs' transmittance rays

bool vplInMedium(VplGpu vpl) { return vpl.normal.w != 0.0; }

// Radiant intensity per unit flux of a medium VPL slot toward unit direction w (from the VPL): p(θ) inside the
// slot's hemisphere (the boundary belongs to the + slot), 0 outside.
float mediumVplIntensity(VplGpu vpl, vec3 w) {
  float side = dot(vpl.normal.xyz, w);
  if (side < 0.0 || (side == 0.0 && vpl.normal.w < 0.0)) return 0.0;
  return hgPhase(dot(vpl.normal.xyz * vpl.normal.w, w), uMedium.scaleGStep.y);
}

// Radiant intensity per unit flux of any slot toward w: cos θ / π (surface) or p(θ) (medium).
float vplIntensity(VplGpu vpl, vec3 w) {
  if (vplInMedium(vpl)) return mediumVplIntensity(vpl, w);
  return max(dot(vpl.normal.xyz, w), 0.0) * ML_INV_PI;
}

float vplTransmittance(vec3 y, vec3 x) {
  if (uMediumPresent == 0) return 1.0;
  return coarseTransmittance(x, y, uCoarseLod);
}
