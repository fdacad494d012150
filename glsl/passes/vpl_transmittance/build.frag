#version 450 core
// vpl_transmittance: per VPL slot a paraboloid tile (the ism layout: slot i is tile i, row-major over uColumns)
// whose texels hold the medium's optical depth along the texel's direction from the VPL, a deep shadow map with
// fixed nodes: the ray's interval [t0, t1] inside the grid's box and the optical depth at the ends of six equal
// segments of it, each integrated from four samples of the coarse grid (media.coarse_level). Nothing outside
// the box attenuates, so six nodes inside it follow the plume where a fixed spacing from the VPL would not.
#include "common/frame.glsl"
#include "common/media.glsl"
#include "common/paraboloid.glsl"
#include "common/vpls.glsl"
#include "shared/Media.h"

uniform int uCount;    // VPL slots
uniform int uTile;     // texels a tile side
uniform int uColumns;  // tiles an atlas row
uniform float uCoarseLod;
uniform int uMediumPresent;  // set with the grid (passes/common/MediaBindings.h); always 1 here

layout(location = 0) out vec4 oA;  // t0, t1 (m from the VPL), optical depth at 1/6, 2/6 of [t0, t1]
layout(location = 1) out vec4 oB;  // optical depth at 3/6 .. 6/6

void main() {
  ivec2 texel = ivec2(gl_FragCoord.xy);
  ivec2 tile = texel / uTile;
  int slot = tile.x + uColumns * tile.y;
  oA = vec4(0.0);
  oB = vec4(0.0);
  if (slot >= uCount) return;
  VplGpu vpl = uVpls[slot];
  if (vpl.positionBounce.w == 0.0) return;
  vec2 uv = (vec2(texel - tile * uTile) + 0.5) / float(uTile) * 2.0 - 1.0;
  float r = length(uv);
  if (r > 1.0) uv /= r;  // the corners outside the disc hold the rim's direction (bilinear lookups reach them)
  vec3 t, b, n = vpl.normal.xyz;
  orthonormalFrame(n, t, b);
  vec3 l = directionFromParaboloid(uv);
  vec3 d = normalize(l.x * t + l.y * b + l.z * n);
  vec3 y = vpl.positionBounce.xyz;
  float t0, t1;
  if (!mediumInterval(y, d, t0, t1)) return;
  t0 = max(t0, 0.0);
  if (!(t1 > t0)) return;
  float h = (t1 - t0) / float(ML_VPL_TRANSMITTANCE_NODES * 4);
  float od[ML_VPL_TRANSMITTANCE_NODES];
  float tau = 0.0;
  for (int k = 0; k < ML_VPL_TRANSMITTANCE_NODES; ++k) {
    for (int s = 0; s < 4; ++s) tau += sigmaTCoarse(y + (t0 + (float(k * 4 + s) + 0.5) * h) * d, uCoarseLod) * h;
    od[k] = tau;
  }
  oA = vec4(t0, t1, od[0], od[1]);
  oB = vec4(od[2], od[3], od[4], od[5]);
}
