#version 450 core
// One SSBC iteration: L_k(x) = ρ_x/π · ∫ max(G(x, y) − b, 0) L_{k−1}(y) dA_y over the visible surfaces within
// the bounding radius r_b = 1/√b of x, read from the pyramids (DESIGN.md §3).
//   brute:        every pixel of the window that covers the bounding sphere on screen (the reference);
//   hierarchical: top-down over the pyramid: a node that is one smooth surface, small as seen from x (radius /
//                 distance below uRefineRatio) and wholly inside the bounding sphere is taken as one patch
//                 (centroid, mean normal, Σ dA, Σ dA·L); a node wholly outside is skipped; others refine.
// The window is the conservative projection of the bounding sphere (radius r_b at view depth z − r_b), capped at
// uMaxRadius pixels: beyond the cap nothing is integrated and the heat map marks the pixel.
#include "common/math.glsl"
#include "passes/ssbc/ssbc.glsl"
#include "shared/Bindings.h"

layout(binding = ML_UNIT_GBUFFER_POSITION) uniform sampler2D uPosition;
layout(binding = ML_UNIT_GBUFFER_NORMAL) uniform sampler2D uNormal;
layout(binding = ML_UNIT_GBUFFER_ALBEDO) uniform sampler2D uAlbedo;
layout(binding = ML_UNIT_SOURCE) uniform sampler2D uViewDepth;
layout(binding = ML_UNIT_SSBC_AREA) uniform sampler2D uArea;
layout(binding = ML_UNIT_SSBC_NORMAL) uniform sampler2D uPatchNormal;
layout(binding = ML_UNIT_SSBC_SHAPE) uniform sampler2D uShape;
layout(binding = ML_UNIT_SSBC_RADIANCE) uniform sampler2D uRadiance;

uniform int uIntegrator;      // ML_SSBC_BRUTE or ML_SSBC_HIERARCHICAL
uniform float uBound;         // b (1/m²), > 0
uniform float uPixelSize;     // s: image-plane size of a pixel at unit distance
uniform float uNearPlane;     // m
uniform int uMaxRadius;       // pixels
uniform int uLevels;          // levels of the pyramids
uniform float uRefineRatio;   // a node is accepted when radius < this × (distance − radius)
uniform ivec2 uSize;

layout(location = 0) out vec4 oRadiance;  // rgb: L_k (W m⁻² sr⁻¹)
layout(location = 1) out vec4 oStats;     // x: patches evaluated, y: 1 if the window was capped


int startLevel(int radius) {
  // The coarsest level whose nodes still split the window (2R + 1 pixels) into at most 4 per axis.
  int level = 0;
  while (level < uLevels - 1 && (2 * radius + 1) > 4 * (1 << level)) ++level;
  return level;
}

void main() {
  ivec2 pixel = ivec2(gl_FragCoord.xy);
  oRadiance = vec4(0.0, 0.0, 0.0, 1.0);
  oStats = vec4(0.0);
  vec4 position = texelFetch(uPosition, pixel, 0);
  if (position.w == 0.0) return;  // background neither gives nor receives
  vec3 gX = position.xyz;
  vec3 gN = texelFetch(uNormal, pixel, 0).xyz;
  float gBoundingRadius = inversesqrt(uBound);
  float depth = texelFetch(uViewDepth, pixel, 0).r;
  float nearest = depth - gBoundingRadius;
  float radiusPixels = nearest > uNearPlane ? gBoundingRadius / (nearest * uPixelSize) : 1e30;
  int radius = int(min(ceil(radiusPixels), float(uMaxRadius)));
  oStats.y = radiusPixels > float(uMaxRadius) ? 1.0 : 0.0;

  vec3 sum = vec3(0.0);
  float samples = 0.0;
  if (uIntegrator == ML_SSBC_BRUTE) {
    ivec2 lo = max(pixel - radius, ivec2(0)), hi = min(pixel + radius, uSize - 1);
    for (int y = lo.y; y <= hi.y; ++y) {
      for (int x = lo.x; x <= hi.x; ++x) {
        ivec2 q = ivec2(x, y);
        vec4 a = texelFetch(uArea, q, 0);
        if (a.w == 0.0 || q == pixel) continue;
        vec3 p = a.xyz / a.w;
        if (dot(p - gX, p - gX) >= gBoundingRadius * gBoundingRadius) continue;
        sum += residualGeometry(gX, gN, p, texelFetch(uNormal, q, 0).xyz, uBound) * texelFetch(uRadiance, q, 0).rgb;
        samples += 1.0;
      }
    }
  } else {
    int level = startLevel(radius);
    ivec3 stack[ML_SSBC_STACK];
    int top = 0;
    ivec2 lo = max(pixel - radius, ivec2(0)) >> level, hi = min(pixel + radius, uSize - 1) >> level;
    for (int y = lo.y; y <= hi.y; ++y)
      for (int x = lo.x; x <= hi.x; ++x) stack[top++] = ivec3(x, y, level);
    while (top > 0) {
      ivec3 node = stack[--top];
      int l = node.z;
      vec4 a = texelFetch(uArea, node.xy, l);
      if (a.w == 0.0) continue;
      if (l == 0 && node.xy == pixel) continue;
      vec3 c = a.xyz / a.w;
      vec4 nr = texelFetch(uPatchNormal, node.xy, l);
      float r = nr.w;
      float dist = length(c - gX);
      if (dist - r >= gBoundingRadius) continue;  // wholly outside the bounding sphere
      bool leaf = l == 0;
      bool accept = leaf;
      if (!leaf) {
        bool isSmooth = texelFetch(uShape, node.xy, l).z != 0.0;
        accept = isSmooth && dist + r < gBoundingRadius && r < uRefineRatio * (dist - r);
      }
      if (accept) {
        if (leaf && dist * dist >= gBoundingRadius * gBoundingRadius) continue;
        sum += residualGeometry(gX, gN, c, normalize(nr.xyz), uBound) * texelFetch(uRadiance, node.xy, l).rgb;
        samples += 1.0;
      } else if (top + 4 <= ML_SSBC_STACK) {
        for (int i = 0; i < 4; ++i) stack[top++] = ivec3(node.xy * 2 + ivec2(i & 1, i >> 1), l - 1);
      } else {
        // Out of stack (never with the start level above): take the node as one patch.
        sum += residualGeometry(gX, gN, c, normalize(nr.xyz), uBound) * texelFetch(uRadiance, node.xy, l).rgb;
        samples += 1.0;
      }
    }
  }
  vec3 albedo = texelFetch(uAlbedo, pixel, 0).rgb;
  oRadiance = vec4(albedo * ML_INV_PI * sum, 1.0);
  oStats.x = samples;
}
