#pragma once
// How a VPL slot (shared/Vpl.h) emits, and the medium between it and a receiver (engine/README.md, Formulas): a
// surface VPL is a cosine emitter, Φ cos θ / π; a medium VPL emits Φ p(θ) with θ from its path's propagation
// direction, one hemisphere per slot. The transmittance between VPL and receiver (media.vpl_transmittance): from
// the VPL's tile of the vpl_transmittance atlas, or marching the density grid's mip level uCoarseLod
// (media.coarse_level) with ML_VPL_TRANSMITTANCE_STEPS samples; 1 without a medium.
#include "common/frame.glsl"
#include "common/media.glsl"
#include "common/paraboloid.glsl"
#include "common/vpls.glsl"
#include "shared/Bindings.h"

layout(binding = ML_UNIT_VPL_TRANSMITTANCE_A) uniform sampler2D uVplTransmittanceA;
layout(binding = ML_UNIT_VPL_TRANSMITTANCE_B) uniform sampler2D uVplTransmittanceB;
uniform int uMediumPresent;     // 1: media_grid is bound
uniform float uCoarseLod;       // mip level of the VPLs' transmittance rays
uniform int uVplTransmittance;  // ML_VPL_TRANSMITTANCE_*
uniform int uVtTile;            // atlas: texels a tile side
uniform int uVtColumns;         // atlas: tiles a row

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

// τ at `dist` from the VPL along one atlas texel's ray: 1 before the grid, the six nodes linear in between, the
// last beyond.
float atlasTexelTransmittance(ivec2 texel, float dist) {
  vec4 a = texelFetch(uVplTransmittanceA, texel, 0);
  if (!(a.y > a.x) || dist <= a.x) return 1.0;
  vec4 b = texelFetch(uVplTransmittanceB, texel, 0);
  float s = clamp((dist - a.x) / (a.y - a.x), 0.0, 1.0) * float(ML_VPL_TRANSMITTANCE_NODES);
  float od[ML_VPL_TRANSMITTANCE_NODES + 1] = float[](0.0, a.z, a.w, b.x, b.y, b.z, b.w);
  int i = min(int(s), ML_VPL_TRANSMITTANCE_NODES - 1);
  return exp(-mix(od[i], od[i + 1], s - float(i)));
}

// The medium's transmittance between VPL slot `index` and receiver x.
float vplTransmittance(int index, VplGpu vpl, vec3 x) {
  if (uMediumPresent == 0 || uVplTransmittance == ML_VPL_TRANSMITTANCE_NONE) return 1.0;
  vec3 y = vpl.positionBounce.xyz;
  if (uVplTransmittance == ML_VPL_TRANSMITTANCE_MARCH) return coarseTransmittance(x, y, uCoarseLod);
  vec3 t, b, n = vpl.normal.xyz;
  orthonormalFrame(n, t, b);
  vec3 local = toFrame(x - y, t, b, n);
  float dist = length(local);
  if (!(dist > 0.0)) return 1.0;
  local.z = max(local.z, 0.0);
  vec2 uv = paraboloidFromDirection(normalize(local));
  vec2 texel = (uv * 0.5 + 0.5) * float(uVtTile) - 0.5;
  ivec2 origin = ivec2(index % uVtColumns, index / uVtColumns) * uVtTile;
  ivec2 base = ivec2(floor(texel));
  vec2 f = texel - vec2(base);
  ivec2 hi = ivec2(uVtTile - 1);
  float t00 = atlasTexelTransmittance(origin + clamp(base, ivec2(0), hi), dist);
  float t10 = atlasTexelTransmittance(origin + clamp(base + ivec2(1, 0), ivec2(0), hi), dist);
  float t01 = atlasTexelTransmittance(origin + clamp(base + ivec2(0, 1), ivec2(0), hi), dist);
  float t11 = atlasTexelTransmittance(origin + clamp(base + ivec2(1, 1), ivec2(0), hi), dist);
  return mix(mix(t00, t10, f.x), mix(t01, t11, f.x), f.y);
}
