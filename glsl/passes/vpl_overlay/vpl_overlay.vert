#version 450 core
// One point per VPL slot (gl_VertexID), projected with the camera. Unused slots (bounce 0) are placed outside the
// clip volume; a VPL behind the visible surface at its pixel (gbuffer.depth) is marked hidden for the whole point.
#include "common/vpls.glsl"
#include "common/view.glsl"
#include "shared/Bindings.h"

layout(binding = ML_UNIT_SOURCE) uniform sampler2D uViewDepth;  // gbuffer.depth: view depth (m), 0 = no surface
uniform vec2 uViewport;                // pixels
uniform float uOccludedDepthTolerance;  // fraction of the surface's depth
uniform float uOccludedBrightness;

layout(location = 0) flat out vec3 vColour;

// Surface VPLs by bounce: 1 yellow, 2 cyan, 3 magenta, 4 and later white; medium VPLs orange; emitter VPLs red.
vec3 bounceColour(int bounce) {
  if (bounce == 1) return vec3(1.0, 0.9, 0.0);
  if (bounce == 2) return vec3(0.0, 0.9, 1.0);
  if (bounce == 3) return vec3(1.0, 0.0, 1.0);
  return vec3(1.0);
}

void main() {
  VplGpu vpl = uVpls[gl_VertexID];
  int bounce = int(vpl.positionBounce.w + 0.5);
  // A medium VPL has two slots (one per half of its sphere): draw it once, in its own colour.
  bool medium = vpl.normal.w != 0.0;
  if (bounce <= 0 || vpl.normal.w < 0.0) {
    gl_Position = vec4(2.0, 2.0, 2.0, 1.0);  // outside the clip volume: the point is dropped
    vColour = vec3(0.0);
    return;
  }
  vec3 p = vpl.positionBounce.xyz;
  vec4 clip = uView.viewProjection * vec4(p, 1.0);
  gl_Position = clip;
  vColour = medium ? vec3(1.0, 0.35, 0.0) : vpl.flux.a == ML_VPL_EMITTER_TAG ? vec3(1.0, 0.1, 0.1) : bounceColour(bounce);
  if (clip.w <= 0.0) return;  // behind the camera: clipped anyway
  ivec2 pixel = ivec2(floor((clip.xy / clip.w * 0.5 + 0.5) * uViewport));
  pixel = clamp(pixel, ivec2(0), ivec2(uViewport) - 1);
  float surface = texelFetch(uViewDepth, pixel, 0).r;
  float depth = dot(p - uView.positionNear.xyz, uView.forwardFar.xyz);
  if (surface > 0.0 && depth > surface * (1.0 + uOccludedDepthTolerance)) vColour *= uOccludedBrightness;
}
