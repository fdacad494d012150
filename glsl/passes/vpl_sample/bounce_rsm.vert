#version 450 core
// Further-bounce reflective shadow map: the scene seen from one source VPL through its paraboloid map
// (engine/README.md, Formulas). The projection is written homogeneously, (x, y) / (|p| + z) in the VPL's frame, so that the
// rasteriser's division gives uv = d.xy / (1 + d.z) at the vertices and clipping stays well-behaved; the
// hemisphere below the VPL's surface is clipped with gl_ClipDistance. Edges are straight in uv (they are
// circular arcs there in truth), so the fragment shader recomputes each texel's point exactly by intersecting
// the texel's ray with the triangle's plane.
#include "common/frame.glsl"
#include "common/instances.glsl"
#include "common/vpls.glsl"
#include "passes/vpl_sample/source.glsl"

layout(location = 0) in vec3 aPosition;
layout(location = 1) in vec3 aNormal;
layout(location = 2) in vec2 aUv;


layout(location = 0) out vec3 vPosition;
layout(location = 1) out vec3 vNormal;
layout(location = 2) out vec2 vUv;
out float gl_ClipDistance[1];

// Points must lie this far above the source's surface (as a fraction of their distance) to be drawn: the
// source's own surface (the plane z = 0) would otherwise project onto the rim of the map and its triangles
// onto chords across it.
const float ML_HORIZON_SLOPE = 1e-3;

void main() {
  VplGpu vpl = uVpls[sourceVpl()];
  vec3 n = vpl.normal.xyz, t, b;
  orthonormalFrame(n, t, b);
  vec3 world = instancePosition(aPosition);
  vec3 local = toFrame(world - vpl.positionBounce.xyz, t, b, n);
  vPosition = world;
  vNormal = instanceNormal(aNormal);
  vUv = aUv;
  gl_Position = vec4(local.xy, 0.0, length(local) + local.z);
  gl_ClipDistance[0] = local.z - ML_HORIZON_SLOPE * length(local);
}
