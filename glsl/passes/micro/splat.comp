#version 450 core
// Micro-rendering [REGSKD10], the cut traversal as a compute dispatch (micro.traversal compute): invocation
// (r, vpl) walks subtree root r of the point hierarchy from the VPL and splats into its tile (splat.glsl).
#include "passes/micro/splat.glsl"

layout(local_size_x = ML_MICRO_GROUP) in;

void main() { microSplatRoot(int(gl_GlobalInvocationID.x), int(gl_WorkGroupID.y)); }
