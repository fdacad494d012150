#version 450 core
// Point splat (ism.splat = raster): vertex k of a batch is point k mod P of VPL uFirstVpl + k / P, taken from the
// VPL's slice of the surface point set and drawn as one 1-pixel point at the centre of its paraboloid texel in
// the VPL's tile (so it never lands in another tile); depth = distance / far, kept nearest by the depth test.
#include "common/ism.glsl"
#include "common/vpls.glsl"

layout(std430, binding = ML_BINDING_ISM_POINTS) readonly buffer IsmPoints { vec4 uPoints[]; };

uniform int uFirstVpl;       // VPL of vertex 0 (batches)
uniform int uPointsPerMap;   // P
uniform int uSlices;         // slices in the point set: VPL i renders slice i mod uSlices
uniform int uTile;           // texels a tile side
uniform int uColumns;        // tiles per atlas row
uniform vec2 uAtlasSize;     // texels
uniform float uFar;          // m

void main() {
  int vplIndex = uFirstVpl + gl_VertexID / uPointsPerMap;
  int j = gl_VertexID % uPointsPerMap;
  VplGpu vpl = uVpls[vplIndex];
  vec3 p = uPoints[(vplIndex % uSlices) * uPointsPerMap + j].xyz;
  vec3 n = vpl.normal.xyz, t, b;
  orthonormalFrame(n, t, b);
  vec3 local = toFrame(p - vpl.positionBounce.xyz, t, b, n);
  float dist = length(local);
  // Unused slots, points below the VPL's surface or on it: outside the clip volume.
  gl_PointSize = 1.0;
  if (vpl.positionBounce.w == 0.0 || !(local.z >= 0.0) || !(dist > 0.0)) {
    gl_Position = vec4(2.0, 2.0, 2.0, 1.0);
    return;
  }
  vec2 texel = vec2(ismTileOrigin(vplIndex, uColumns, uTile) + ismTexel(local, uTile)) + 0.5;
  float depth = min(dist / uFar, ML_ISM_EMPTY_DEPTH);
  gl_Position = vec4(texel / uAtlasSize * 2.0 - 1.0, depth * 2.0 - 1.0, 1.0);
}
