#version 450 core
// Level 0 of the shading hierarchy from the G-buffer: per pixel its position (w = 1 for geometry) and unit normal,
// with w = ML_GATHER_EDGE_ANGLE where the pixel borders a discontinuity: a 4-neighbour that is background, whose
// normal differs by more than the normal tolerance, or that lies off the pixel's tangent plane by more than the
// depth tolerance × the view distance. Also the level's smooth flag (1 for geometry).
#include "common/view.glsl"
#include "passes/vpl_gather/hierarchy.glsl"

layout(binding = ML_UNIT_GBUFFER_POSITION) uniform sampler2D uPosition;
layout(binding = ML_UNIT_GBUFFER_NORMAL) uniform sampler2D uNormal;
uniform float uCosNormalTolerance;
uniform float uDepthTolerance;  // fraction of the view distance

layout(location = 0) out vec4 oPosition;
layout(location = 1) out vec4 oNormal;
layout(location = 2) out vec4 oSmooth;

void main() {
  ivec2 p = ivec2(gl_FragCoord.xy);
  oPosition = vec4(0.0);
  oNormal = vec4(0.0, 0.0, 0.0, ML_GATHER_EDGE_ANGLE);
  oSmooth = vec4(0.0);
  if (any(greaterThanEqual(p, uImageSize))) return;
  vec4 position = texelFetch(uPosition, p, 0);
  if (position.w == 0.0) return;
  vec3 x = position.xyz;
  vec3 n = normalize(texelFetch(uNormal, p, 0).xyz);
  float tolerance = uDepthTolerance * distance(x, uView.positionNear.xyz);
  bool edge = false;
  const ivec2 offsets[4] = ivec2[4](ivec2(1, 0), ivec2(-1, 0), ivec2(0, 1), ivec2(0, -1));
  for (int k = 0; k < 4; ++k) {
    ivec2 q = p + offsets[k];
    if (any(lessThan(q, ivec2(0))) || any(greaterThanEqual(q, uImageSize))) continue;
    vec4 pq = texelFetch(uPosition, q, 0);
    if (pq.w == 0.0) {
      edge = true;
      break;
    }
    vec3 nq = normalize(texelFetch(uNormal, q, 0).xyz);
    if (dot(n, nq) < uCosNormalTolerance || abs(dot(n, pq.xyz - x)) > tolerance) {
      edge = true;
      break;
    }
  }
  oPosition = vec4(x, 1.0);
  oNormal = vec4(n, edge ? ML_GATHER_EDGE_ANGLE : 0.0);
  oSmooth = vec4(1.0, 0.0, 0.0, 1.0);
}
