#version 450 core
// Smooth flag of level l >= 1: 1 where the block is all geometry (its pixels inside the image), holds no
// discontinuity (hier_base.frag's per-pixel test) and its normals lie within the tolerance of its mean normal.
// A smooth block's mean position and normal stand for all its pixels: the gather may shade it there.
#include "passes/vpl_gather/hierarchy.glsl"

layout(binding = ML_UNIT_GATHER_LEVEL_POSITION) uniform sampler2D uLevelPosition;
layout(binding = ML_UNIT_GATHER_LEVEL_NORMAL) uniform sampler2D uLevelNormal;
uniform int uLevel;
uniform float uNormalTolerance;  // radians

layout(location = 0) out vec4 oSmooth;

void main() {
  ivec2 t = ivec2(gl_FragCoord.xy);
  bool smoothBlock = fullBlock(t, uLevel, texelFetch(uLevelPosition, t, uLevel)) &&
                     texelFetch(uLevelNormal, t, uLevel).w <= uNormalTolerance;
  oSmooth = vec4(smoothBlock ? 1.0 : 0.0, 0.0, 0.0, 1.0);
}
