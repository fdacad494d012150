#version 450 core
// Exact per-tile VPL culling (the clustering idea of [OBA12], made conservative): invocation (w, tile) writes the
// tile's word w, bit j set when VPL slot 32w + j may light some pixel of the tile. A slot is cleared only when its
// contribution is zero for every receiver in the tile's bounds (passes/vpl_gather/GatherCullMath.h, the CPU twin):
// an empty slot; a surface VPL whose hemisphere misses the tile's box (n_y · (x − y) <= 0 at every corner); or a
// VPL no receiver can face (for normals within the cone (a, α), n · (y − x) <= cos α · max a · (y − x) + sin α ·
// max |y − x| <= 0 over the box).
#include "common/vpls.glsl"
#include "shared/Bindings.h"

layout(local_size_x = 64) in;
layout(binding = ML_UNIT_GATHER_TILE_MIN) uniform sampler2D uTileMin;
layout(binding = ML_UNIT_GATHER_TILE_MAX) uniform sampler2D uTileMax;
layout(binding = ML_UNIT_GATHER_TILE_CONE) uniform sampler2D uTileCone;
layout(std430, binding = ML_BINDING_GATHER_CULL) writeonly buffer CullBits { uint uCullBits[]; };
uniform int uCount;   // VPL slots
uniform int uWords;   // ceil(uCount / 32)
uniform int uTilesX;
uniform int uTiles;

bool mayLight(VplGpu vpl, vec3 center, vec3 extent, vec3 axis, float cosA) {
  if (vpl.positionBounce.w == 0.0) return false;
  vec3 y = vpl.positionBounce.xyz;
  if (vpl.normal.w == 0.0) {  // a surface VPL (vplInMedium is false)
    // max over the box of n_y · (x − y): a linear function is largest at a corner.
    vec3 n = vpl.normal.xyz;
    if (dot(n, center - y) + dot(abs(n), extent) <= 0.0) return false;
  }
  if (cosA > 0.0) {
    vec3 w = y - center;
    float facing = dot(axis, w) + dot(abs(axis), extent);  // max over the box of a · (y − x)
    float farthest = length(abs(w) + extent);              // max over the box of |y − x|
    float sinA = sqrt(max(1.0 - cosA * cosA, 0.0));
    if (cosA * facing + sinA * farthest <= 0.0) return false;
  }
  return true;
}

void main() {
  int w = int(gl_GlobalInvocationID.x), tile = int(gl_GlobalInvocationID.y);
  if (w >= uWords || tile >= uTiles) return;
  ivec2 t = ivec2(tile % uTilesX, tile / uTilesX);
  vec4 lo = texelFetch(uTileMin, t, 0);
  uint mask = 0u;
  if (lo.w > 0.0) {
    vec3 hi = texelFetch(uTileMax, t, 0).xyz;
    vec4 cone = texelFetch(uTileCone, t, 0);
    vec3 center = 0.5 * (lo.xyz + hi), extent = 0.5 * (hi - lo.xyz);
    for (int j = 0; j < 32; ++j) {
      int i = 32 * w + j;
      if (i >= uCount) break;
      if (mayLight(uVpls[i], center, extent, cone.xyz, cone.w)) mask |= 1u << uint(j);
    }
  }
  uCullBits[tile * uWords + w] = mask;
}
