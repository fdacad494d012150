#version 450 core
// Interleaved sampling's blur on one level of the shading hierarchy: like resolve.frag, texels around t holding
// every VPL subset are averaged, keeping only shaded neighbours on the same smooth surface (distance to the
// camera within a relative tolerance, normals within an angle). No albedo yet: hier_upsample.frag applies it.
#include "common/view.glsl"
#include "shared/Bindings.h"

layout(binding = ML_UNIT_GATHER_LEVEL_POSITION) uniform sampler2D uLevelPosition;
layout(binding = ML_UNIT_GATHER_LEVEL_NORMAL) uniform sampler2D uLevelNormal;
layout(binding = ML_UNIT_GATHER_BOUNDED) uniform sampler2D uBounded;
layout(binding = ML_UNIT_GATHER_RESIDUAL) uniform sampler2D uResidual;
layout(binding = ML_UNIT_GATHER_EMITTER) uniform sampler2D uEmitter;
uniform int uLevel;
uniform int uInterleave;
uniform float uDepthTolerance;
uniform float uCosNormalTolerance;

layout(location = 0) out vec4 oBounded;   // a: 1 where shaded
layout(location = 1) out vec4 oResidual;  // a: the texel's culled fraction
layout(location = 2) out vec4 oEmitter;

void main() {
  ivec2 t = ivec2(gl_FragCoord.xy);
  ivec2 size = textureSize(uBounded, uLevel);
  oBounded = vec4(0.0);
  oResidual = vec4(0.0);
  oEmitter = vec4(0.0);
  vec4 own = texelFetch(uBounded, t, uLevel);
  if (own.a < 0.5) return;
  vec3 eye = uView.positionNear.xyz;
  float depth = distance(texelFetch(uLevelPosition, t, uLevel).xyz, eye);
  vec3 normal = texelFetch(uLevelNormal, t, uLevel).xyz;
  // A window centred on t: for odd k the k×k texels around it; for even k the (k+1)×(k+1) texels with the outer
  // rows and columns at half weight (the two ends of a row hold the same subset, so each subset counts once). A
  // window of k×k texels from t − k/2 (resolve.frag at full resolution) would shift the light by half a texel:
  // 2^(l−1) pixels at level l, a visible displacement and several per cent of energy at the coarse levels.
  int k = uInterleave;
  int r = k / 2;
  bool even = (k & 1) == 0;
  vec3 bounded = vec3(0.0), residual = vec3(0.0), emitter = vec3(0.0);
  float weight = 0.0;
  for (int dy = -r; dy <= r; ++dy) {
    for (int dx = -r; dx <= r; ++dx) {
      ivec2 q = t + ivec2(dx, dy);
      if (any(lessThan(q, ivec2(0))) || any(greaterThanEqual(q, size))) continue;
      vec4 bq = texelFetch(uBounded, q, uLevel);
      if (bq.a < 0.5) continue;
      float dq = distance(texelFetch(uLevelPosition, q, uLevel).xyz, eye);
      vec3 nq = texelFetch(uLevelNormal, q, uLevel).xyz;
      bool same = (dx == 0 && dy == 0) ||
                  (abs(dq - depth) <= uDepthTolerance * depth && dot(nq, normal) >= uCosNormalTolerance);
      if (!same) continue;
      float w = (even && abs(dx) == r ? 0.5 : 1.0) * (even && abs(dy) == r ? 0.5 : 1.0);
      bounded += w * bq.rgb;
      residual += w * texelFetch(uResidual, q, uLevel).rgb;
      emitter += w * texelFetch(uEmitter, q, uLevel).rgb;
      weight += w;
    }
  }
  oBounded = vec4(bounded / weight, 1.0);
  oResidual = vec4(residual / weight, texelFetch(uResidual, t, uLevel).a);
  oEmitter = vec4(emitter / weight, 1.0);
}
