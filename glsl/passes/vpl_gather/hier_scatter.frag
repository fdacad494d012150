#version 450 core
// Hierarchical shading: the gather of level l ran over the level's work list into a compact target; this puts each
// result back at its texel of level l (where hier_need.frag recorded its place), zeros (a = 0: not shaded) elsewhere.
#include "shared/Bindings.h"

layout(binding = ML_UNIT_GATHER_NEED) uniform sampler2D uPlace;  // rg: place in the compact target; r < 0: none
layout(binding = ML_UNIT_GATHER_BOUNDED) uniform sampler2D uCompactBounded;
layout(binding = ML_UNIT_GATHER_RESIDUAL) uniform sampler2D uCompactResidual;
layout(binding = ML_UNIT_GATHER_EMITTER) uniform sampler2D uCompactEmitter;
uniform int uLevel;

layout(location = 0) out vec4 oBounded;
layout(location = 1) out vec4 oResidual;
layout(location = 2) out vec4 oEmitter;

void main() {
  vec2 place = texelFetch(uPlace, ivec2(gl_FragCoord.xy), uLevel).rg;
  oBounded = vec4(0.0);
  oResidual = vec4(0.0);
  oEmitter = vec4(0.0);
  if (place.r < 0.0) return;
  ivec2 q = ivec2(place);
  oBounded = texelFetch(uCompactBounded, q, 0);
  oResidual = texelFetch(uCompactResidual, q, 0);
  oEmitter = texelFetch(uCompactEmitter, q, 0);
}
