#version 450 core
// One coarser level of the G-buffer pyramid: sums of the 2×2 children, the bounding radius around the
// meanPosition, and the discontinuity test: a node is one smooth surface when its four children are smooth and
// covered, their normals agree with the mean within a tolerance and its points lie near its mean plane (within a
// fraction of its nearest view depth: a depth step is a discontinuity, a slanted plane is not). The thickness is
// bounded from the children's: a child's points lie within its own slab (thickness t_i about its mean plane) and
// sphere (r_i), so their distance from the parent's plane is at most |m · (p_i − p)| + t_i + r_i |m − n_i|.
#include "shared/Ssbc.h"

layout(binding = ML_UNIT_SSBC_AREA) uniform sampler2D uArea;
layout(binding = ML_UNIT_SSBC_NORMAL) uniform sampler2D uNormal;
layout(binding = ML_UNIT_SSBC_SHAPE) uniform sampler2D uShape;
// The pass restricts the inputs' level range to the level below the one written, so lod 0 is that level.
uniform float uCosNormalTolerance;
uniform float uDepthTolerance;  // relative

layout(location = 0) out vec4 oArea;
layout(location = 1) out vec4 oNormal;
layout(location = 2) out vec4 oShape;  // x: nearest view depth, y: thickness, z: smooth flag, w: normal spread (rad)

void main() {
  ivec2 base = ivec2(gl_FragCoord.xy) * 2;
  const int l = 0;
  vec4 a[4], n[4], s[4];
  vec4 area = vec4(0.0), normal = vec4(0.0);
  vec4 shape = vec4(1e30, 0.0, 1.0, 0.0);
  float spread = 0.0;
  for (int i = 0; i < 4; ++i) {
    ivec2 c = base + ivec2(i & 1, i >> 1);
    a[i] = texelFetch(uArea, c, l);
    n[i] = texelFetch(uNormal, c, l);
    s[i] = texelFetch(uShape, c, l);
    area += a[i];
    normal.xyz += n[i].xyz;
    if (a[i].w > 0.0) shape.x = min(shape.x, s[i].x);
    if (s[i].z == 0.0 || a[i].w == 0.0) shape.z = 0.0;
  }
  if (area.w > 0.0) {
    vec3 meanPosition = area.xyz / area.w;
    vec3 mean = normalize(normal.xyz + vec3(1e-30));
    float radius = 0.0, thickness = 0.0;
    for (int i = 0; i < 4; ++i) {
      if (a[i].w == 0.0) continue;
      vec3 p = a[i].xyz / a[i].w;
      vec3 childMean = normalize(n[i].xyz + vec3(1e-30));
      radius = max(radius, length(p - meanPosition) + n[i].w);
      float c = dot(childMean, mean);
      if (c < uCosNormalTolerance) shape.z = 0.0;
      // Largest angle between a point's normal and the mean: the child's mean's angle plus its own spread.
      spread = max(spread, acos(clamp(c, -1.0, 1.0)) + s[i].w);
      thickness = max(thickness, abs(dot(mean, p - meanPosition)) + s[i].y + n[i].w * length(mean - childMean));
    }
    if (thickness > uDepthTolerance * shape.x) shape.z = 0.0;
    shape.y = thickness;
    normal.w = radius;
    shape.w = spread;
  } else {
    shape.z = 0.0;
  }
  oArea = area;
  oNormal = normal;
  oShape = shape;
}
