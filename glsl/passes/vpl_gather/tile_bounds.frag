#version 450 core
// Bounds of one 16×16-pixel tile for exact VPL culling: the box around its geometry pixels' positions and a cone
// around their unit normals (axis: the normalised mean; w: the cosine of the widest pixel's angle, lowered by
// 1e-4 so that rounding cannot cull a pixel on the cone's rim).
#include "shared/Bindings.h"

layout(binding = ML_UNIT_GBUFFER_POSITION) uniform sampler2D uPosition;
layout(binding = ML_UNIT_GBUFFER_NORMAL) uniform sampler2D uNormal;
uniform ivec2 uImageSize;
uniform int uTileSize;

layout(location = 0) out vec4 oMin;   // xyz: min corner; w: geometry pixels
layout(location = 1) out vec4 oMax;   // xyz: max corner
layout(location = 2) out vec4 oCone;  // xyz: axis; w: cos of the half-angle (-1: every direction)

void main() {
  ivec2 origin = ivec2(gl_FragCoord.xy) * uTileSize;
  ivec2 end = min(origin + uTileSize, uImageSize);
  vec3 lo = vec3(3.0e38), hi = vec3(-3.0e38), sum = vec3(0.0);
  float count = 0.0;
  for (int y = origin.y; y < end.y; ++y) {
    for (int x = origin.x; x < end.x; ++x) {
      vec4 p = texelFetch(uPosition, ivec2(x, y), 0);
      if (p.w == 0.0) continue;
      lo = min(lo, p.xyz);
      hi = max(hi, p.xyz);
      sum += normalize(texelFetch(uNormal, ivec2(x, y), 0).xyz);
      count += 1.0;
    }
  }
  oMin = vec4(lo, count);
  oMax = vec4(hi, 0.0);
  oCone = vec4(0.0, 0.0, 1.0, -1.0);
  float len = length(sum);
  if (count == 0.0 || !(len > 1e-3 * count)) return;
  vec3 axis = sum / len;
  float cosMin = 1.0;
  for (int y = origin.y; y < end.y; ++y) {
    for (int x = origin.x; x < end.x; ++x) {
      if (texelFetch(uPosition, ivec2(x, y), 0).w == 0.0) continue;
      cosMin = min(cosMin, dot(axis, normalize(texelFetch(uNormal, ivec2(x, y), 0).xyz)));
    }
  }
  oCone = vec4(axis, cosMin - 1e-4);
}
