#pragma once
// Imperfect shadow maps (ism pass): VPL i's paraboloid depth map is tile i of one atlas, row-major over
// `columns` tiles of `tile` texels a side; a direction d (VPL frame, z = normal, d.z >= 0) is at
// uv = d.xy / (1 + d.z) (engine/README.md, Formulas), texel ((uv + 1) / 2) · tile; texels hold distance / far. CPU twins:
// engine/passes/ism/IsmMath.h.
#include "common/frame.glsl"
#include "common/paraboloid.glsl"
#include "common/pcf.glsl"
#include "shared/Ism.h"

ivec2 ismTileOrigin(int vpl, int columns, int tile) { return ivec2(vpl % columns, vpl / columns) * tile; }

// Texel of `local` (a point in the VPL's frame with local.z >= 0, not at the origin) in its tile.
ivec2 ismTexel(vec3 local, int tile) {
  vec2 uv = paraboloidFromDirection(normalize(local));
  return clamp(ivec2(floor((uv * 0.5 + 0.5) * float(tile))), ivec2(0), ivec2(tile - 1));
}

// World size (m) of one texel at distance `dist` in direction uv: 4 · dist / (tile · (1 + |uv|²)).
float ismTexelFootprint(float dist, vec2 uv, int tile) { return 4.0 * dist / (float(tile) * (1.0 + dot(uv, uv))); }

// Fraction of the VPL (index, at y with normal n) that receiver x (normal nx) sees, by a 2×2 bilinear
// percentage-closer lookup in its tile (the atlas: r = distance / far, g = footprint of a filled value, ≥ 1). The receiver moves along its normal by `normalOffset` texel footprints
// and its distance shrinks by `depthBias` footprints (times 1 + (slope − 1) g, slope = 1 / cos θ_x of its surface seen
// from the VPL, at most ML_ISM_MAX_BIAS_SLOPE, g the footprint of a value pull-push filled) before the comparison (both in the paraboloid's texels at
// the receiver's distance and uv, so the bias follows the map's resolution across the hemisphere).
float ismVisibility(sampler2D atlas, int index, vec3 y, vec3 n, vec3 x, vec3 nx, int tile, int columns, float far,
                    float depthBias, float normalOffset) {
  vec3 t, b;
  orthonormalFrame(n, t, b);
  vec3 local0 = toFrame(x - y, t, b, n);
  float dist0 = length(local0);
  vec2 uv0 = paraboloidFromDirection(local0 / max(dist0, 1e-20));
  vec3 q = x + nx * (normalOffset * ismTexelFootprint(dist0, uv0, tile));
  vec3 local = toFrame(q - y, t, b, n);
  local.z = max(local.z, 0.0);
  float dist = length(local);
  if (!(dist > 0.0)) return 1.0;
  vec2 uv = paraboloidFromDirection(local / dist);
  // Slope-scaled: across one texel the receiver's own surface spans footprint / cos θ_x in depth.
  float cosX = dot(nx, (y - x) / max(length(y - x), 1e-20));
  float slope = min(1.0 / max(cosX, 1e-6), ML_ISM_MAX_BIAS_SLOPE);
  float footprint = depthBias * ismTexelFootprint(dist, uv, tile);
  vec2 texel = (uv * 0.5 + 0.5) * float(tile) - 0.5;
  // 2×2 percentage-closer lookup (pcf.glsl's, per tap). A texel that pull-push filled from a coarser level holds a
  // depth averaged over its footprint g (channel g, in texels; splatted texels 1): across it the receiver's own
  // surface spans (slope − 1) · g more texel footprints of depth when seen at an angle (none when facing the VPL,
  // so contact shadows keep the plain bias). Bias = depthBias · footprint · (1 + (slope − 1) g).
  vec2 base = floor(texel);
  vec2 w = texel - base;
  ivec2 origin = ismTileOrigin(index, columns, tile);
  float lit = 0.0;
  for (int j = 0; j < 4; ++j) {
    ivec2 o = ivec2(j & 1, j >> 1);
    ivec2 tc = clamp(ivec2(base) + o, ivec2(0), ivec2(tile - 1));
    vec2 stored = texelFetch(atlas, origin + tc, 0).rg;
    float weight = (o.x == 1 ? w.x : 1.0 - w.x) * (o.y == 1 ? w.y : 1.0 - w.y);
    lit += dist - footprint * (1.0 + (slope - 1.0) * max(stored.y, 1.0)) <= stored.x * far ? weight : 0.0;
  }
  return lit;
}
