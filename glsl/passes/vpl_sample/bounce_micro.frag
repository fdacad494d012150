#version 450 core
// Texel of a micro-rendered further-bounce RSM (bounce_micro.comp wrote, per texel, the nearest distance and the
// node that has it): the point on the texel's centre ray at that distance, the node's normal (facing the source)
// and albedo (its surfaces' area-weighted mean, MicroHierarchyGpu), and the same reflected flux as bounce_rsm.frag,
// Φ_p = ρ · Φ_j · cos θ / π · ω_p · τ. Both buffers are reset for the next map here.
#include "common/frame.glsl"
#include "common/math.glsl"
#include "common/micro.glsl"
#include "common/paraboloid.glsl"
// vpl_light: the medium between the source and the texel (marched; vpl_transmittance runs later).
#include "common/vpl_light.glsl"
#include "common/vpls.glsl"
#include "passes/vpl_sample/source.glsl"

layout(std430, binding = ML_BINDING_ISM_DEPTH_BITS) buffer BounceDepthBits { uint uDepthBits[]; };
layout(std430, binding = ML_BINDING_BOUNCE_MICRO_NODES) buffer BounceNodes { uint uNodeOf[]; };
layout(std430, binding = ML_BINDING_MICRO_BOUNCE_NODES) readonly buffer MicroBounceNodes { uvec4 uBounceNodes[]; };

uniform int uResolution;  // texels a side
uniform int uLayer;       // the source's layer
uniform float uFar;       // m

layout(location = 0) out vec4 oPosition;  // xyz world position (m), w = 1
layout(location = 1) out vec4 oNormal;    // xyz unit normal on the source's side, w = 1
layout(location = 2) out vec4 oFlux;      // rgb reflected flux Φ_p (W), w = solid angle ω_p (sr)

void main() {
  ivec2 q = ivec2(gl_FragCoord.xy);
  uint i = uint(uLayer * uResolution * uResolution + q.y * uResolution + q.x);
  float depth = uintBitsToFloat(uDepthBits[i]);
  uint node = uNodeOf[i];
  uDepthBits[i] = floatBitsToUint(float(ML_ISM_EMPTY_DEPTH));
  uNodeOf[i] = ML_MICRO_INNER;
  if (node == ML_MICRO_INNER) discard;
  VplGpu vpl = uVpls[sourceVpl()];
  vec3 origin = vpl.positionBounce.xyz, n = vpl.normal.xyz, t, b;
  orthonormalFrame(n, t, b);
  vec2 uv = (vec2(q) + 0.5) / float(uResolution) * 2.0 - 1.0;
  vec3 local = directionFromParaboloid(uv);
  vec3 dir = t * local.x + b * local.y + n * local.z;
  vec3 p = origin + (depth * uFar) * dir;
  vec3 sn = unpackOctahedral(uNodes[node].links.y);
  if (dot(sn, origin - p) < 0.0) sn = -sn;
  vec3 albedo = unpackUnorm4x8(uBounceNodes[node].x).rgb;
  float texelArea = 4.0 / float(uResolution * uResolution);
  float omega = paraboloidSolidAngleDensity(uv) * texelArea;
  oPosition = vec4(p, 1.0);
  oNormal = vec4(sn, 1.0);
  oFlux = vec4(albedo * vpl.flux.rgb * (sourceScale() * local.z * ML_INV_PI * omega * vplTransmittance(sourceVpl(), vpl, p)),
               omega);
}
