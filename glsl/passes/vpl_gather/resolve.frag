#version 450 core
// Puts interleaved sampling back together [Seg06] and applies the albedo: the k×k block of pixels around x (one
// pixel of each VPL subset) is averaged, keeping only neighbours on the same smooth surface (view depth within a
// relative tolerance, normals within an angle), then L = ρ_x/π · E. k = 1 just applies ρ/π.
#include "common/math.glsl"
#include "shared/Bindings.h"

layout(binding = ML_UNIT_GBUFFER_NORMAL) uniform sampler2D uNormal;
layout(binding = ML_UNIT_GBUFFER_ALBEDO) uniform sampler2D uAlbedo;
layout(binding = ML_UNIT_SOURCE) uniform sampler2D uViewDepth;
layout(binding = ML_UNIT_GATHER_BOUNDED) uniform sampler2D uBounded;
layout(binding = ML_UNIT_GATHER_RESIDUAL) uniform sampler2D uResidual;
layout(binding = ML_UNIT_GATHER_EMITTER) uniform sampler2D uEmitter;

uniform int uInterleave;
uniform float uDepthTolerance;  // relative to the pixel's view depth
uniform float uCosNormalTolerance;

layout(location = 0) out vec4 oIndirect;  // rgb: bounded indirect radiance ρ/π · E_b
layout(location = 1) out vec4 oResidual;  // rgb: the clamped-away part ρ/π · E_r
layout(location = 2) out vec4 oEmitter;   // rgb: bounded direct light from the emitter VPLs
layout(location = 3) out vec4 oLevel;     // r: the level shaded at (0; -1 background); g: fraction of VPLs culled

void main() {
  ivec2 pixel = ivec2(gl_FragCoord.xy);
  ivec2 size = textureSize(uBounded, 0);
  float depth = texelFetch(uViewDepth, pixel, 0).r;
  vec4 normal = texelFetch(uNormal, pixel, 0);
  oIndirect = vec4(0.0, 0.0, 0.0, 1.0);
  oResidual = vec4(0.0, 0.0, 0.0, 1.0);
  oEmitter = vec4(0.0, 0.0, 0.0, 1.0);
  oLevel = vec4(-1.0, 0.0, 0.0, 1.0);
  if (normal.w == 0.0) return;
  oLevel = vec4(0.0, texelFetch(uResidual, pixel, 0).a, 0.0, 1.0);
  int k = uInterleave;
  int lo = -(k / 2);
  vec3 bounded = vec3(0.0), residual = vec3(0.0), emitter = vec3(0.0);
  float weight = 0.0;
  for (int dy = lo; dy < lo + k; ++dy) {
    for (int dx = lo; dx < lo + k; ++dx) {
      ivec2 q = pixel + ivec2(dx, dy);
      if (any(lessThan(q, ivec2(0))) || any(greaterThanEqual(q, size))) continue;
      vec4 nq = texelFetch(uNormal, q, 0);
      if (nq.w == 0.0) continue;
      float dq = texelFetch(uViewDepth, q, 0).r;
      bool same = (dx == 0 && dy == 0) ||
                  (abs(dq - depth) <= uDepthTolerance * depth && dot(nq.xyz, normal.xyz) >= uCosNormalTolerance);
      if (!same) continue;
      bounded += texelFetch(uBounded, q, 0).rgb;
      residual += texelFetch(uResidual, q, 0).rgb;
      emitter += texelFetch(uEmitter, q, 0).rgb;
      weight += 1.0;
    }
  }
  vec3 albedo = texelFetch(uAlbedo, pixel, 0).rgb * ML_INV_PI;
  oIndirect = vec4(albedo * bounded / weight, 1.0);
  oResidual = vec4(albedo * residual / weight, 1.0);
  oEmitter = vec4(albedo * emitter / weight, 1.0);
}
