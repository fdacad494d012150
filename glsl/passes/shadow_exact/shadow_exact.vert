#version 450 core
// One instance per (VPL, hemicube face): the scene's real triangles through that face's 90° perspective view,
// placed in its tile of the atlas. The tile's four side planes are clip distances, so nothing spills into a
// neighbouring tile; the depth is written by the fragment shader as linear distance.
#include "common/frame.glsl"
#include "common/instances.glsl"
#include "common/vpl_shadow.glsl"
#include "common/vpls.glsl"

layout(location = 0) in vec3 aPosition;

uniform int uFirstVpl;        // VPL of instance 0 (batches)
uniform int uResolution;      // texels a tile side
uniform int uAtlasColumns;    // tiles per atlas row
uniform vec2 uAtlasSize;      // texels

layout(location = 0) out vec3 vToPoint;  // world-space point − VPL (m)
out float gl_ClipDistance[5];

// Points must lie at least this far (as a fraction of their distance) in front of a face to be drawn: the VPL's
// own surface lies in the plane z = 0 of its frame, where face 0's w = z would be ~0 and the projection
// degenerate.
const float ML_FACE_NEAR_SLOPE = 1e-3;

void main() {
  int vplIndex = uFirstVpl + gl_InstanceID / ML_VPL_SHADOW_FACES;
  int face = gl_InstanceID % ML_VPL_SHADOW_FACES;
  VplGpu vpl = uVpls[vplIndex];
  vec3 n = vpl.normal.xyz, t, b;
  orthonormalFrame(n, t, b);
  vToPoint = instancePosition(aPosition) - vpl.positionBounce.xyz;
  vec3 local = toFrame(vToPoint, t, b, n);
  vec3 f = hemicubeFaceCoordinates(face, local);
  gl_ClipDistance[0] = f.z - f.x;
  gl_ClipDistance[1] = f.z + f.x;
  gl_ClipDistance[2] = f.z - f.y;
  gl_ClipDistance[3] = f.z + f.y;
  gl_ClipDistance[4] = f.z - ML_FACE_NEAR_SLOPE * length(local);
  // Face NDC (a/c, b/c) in [−1, 1] -> atlas NDC of the tile, kept homogeneous (w = c).
  vec2 origin = vec2(shadowTileOrigin(vplIndex * ML_VPL_SHADOW_FACES + face, uAtlasColumns, uResolution));
  vec2 scale = float(uResolution) / uAtlasSize;
  vec2 offset = (2.0 * origin + float(uResolution)) / uAtlasSize - 1.0;
  // Unused slots (no flux) are pushed outside the clip volume.
  float w = vpl.positionBounce.w > 0.0 ? f.z : -1.0;
  gl_Position = vec4(f.xy * scale + offset * f.z, 0.0, w);
}
