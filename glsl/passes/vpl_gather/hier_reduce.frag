#version 450 core
// Level l+1 of the shading hierarchy from its 2×2 children at level l (the only level the source textures expose):
// the mean position of the geometry pixels (w: how many), their mean unit normal and a cone around it holding every
// child's cone (half-angle = max over children of the angle to the child's axis + the child's half-angle).
#include "passes/vpl_gather/hierarchy.glsl"

layout(binding = ML_UNIT_GATHER_LEVEL_POSITION) uniform sampler2D uFinePosition;
layout(binding = ML_UNIT_GATHER_LEVEL_NORMAL) uniform sampler2D uFineNormal;

layout(location = 0) out vec4 oPosition;
layout(location = 1) out vec4 oNormal;

void main() {
  ivec2 p = ivec2(gl_FragCoord.xy) * 2;
  vec3 sumPosition = vec3(0.0), sumNormal = vec3(0.0);
  float count = 0.0;
  vec4 normals[4];
  float weights[4];
  for (int k = 0; k < 4; ++k) {
    ivec2 c = p + ivec2(k & 1, k >> 1);
    vec4 position = texelFetch(uFinePosition, c, 0);
    normals[k] = texelFetch(uFineNormal, c, 0);
    weights[k] = position.w;
    if (position.w <= 0.0) continue;
    sumPosition += position.xyz * position.w;
    sumNormal += normals[k].xyz * position.w;
    count += position.w;
  }
  oPosition = vec4(0.0);
  oNormal = vec4(0.0, 0.0, 0.0, ML_GATHER_EDGE_ANGLE);
  if (count <= 0.0) return;
  float len = length(sumNormal);
  if (!(len > 1e-6)) {
    oPosition = vec4(sumPosition / count, count);
    return;
  }
  vec3 axis = sumNormal / len;
  float angle = 0.0;
  for (int k = 0; k < 4; ++k) {
    if (weights[k] <= 0.0) continue;
    angle = max(angle, acos(clamp(dot(axis, normals[k].xyz), -1.0, 1.0)) + normals[k].w);
  }
  oPosition = vec4(sumPosition / count, count);
  oNormal = vec4(axis, min(angle, ML_GATHER_EDGE_ANGLE));
}
