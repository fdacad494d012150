#version 450 core
// Point splat (ism.splat = compute): invocation (j, vpl) projects point j of the VPL's slice into its tile and
// keeps the nearest by atomicMin on the depth's float bits (non-negative floats order like their bit patterns).
#include "common/ism.glsl"
#include "common/vpls.glsl"

layout(local_size_x = ML_ISM_SPLAT_GROUP) in;
layout(std430, binding = ML_BINDING_ISM_POINTS) readonly buffer IsmPoints { vec4 uPoints[]; };
layout(std430, binding = ML_BINDING_ISM_DEPTH_BITS) buffer IsmDepthBits { uint uDepthBits[]; };

uniform int uFirstVpl;
uniform int uPointsPerMap;
uniform int uSlices;
uniform int uTile;
uniform int uColumns;
uniform int uAtlasWidth;  // texels
uniform float uFar;       // m

void main() {
  int j = int(gl_GlobalInvocationID.x);
  int vplIndex = uFirstVpl + int(gl_WorkGroupID.y);
  if (j >= uPointsPerMap) return;
  VplGpu vpl = uVpls[vplIndex];
  if (vpl.positionBounce.w == 0.0) return;
  vec3 p = uPoints[(vplIndex % uSlices) * uPointsPerMap + j].xyz;
  vec3 n = vpl.normal.xyz, t, b;
  orthonormalFrame(n, t, b);
  vec3 local = toFrame(p - vpl.positionBounce.xyz, t, b, n);
  float dist = length(local);
  if (!(local.z >= 0.0) || !(dist > 0.0)) return;
  ivec2 texel = ismTileOrigin(vplIndex, uColumns, uTile) + ismTexel(local, uTile);
  float depth = min(dist / uFar, ML_ISM_EMPTY_DEPTH);
  atomicMin(uDepthBits[texel.y * uAtlasWidth + texel.x], floatBitsToUint(depth));
}
