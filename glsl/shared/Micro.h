#pragma once
// Micro-rendering [REGSKD10] (micro pass): the point hierarchy as the GPU reads it, and its constants (C++ and
// GLSL). Node k is two vec4s: sphere (centre xyz, radius w; a leaf's w is its disc radius) and normal/skip (a leaf's
// unit disc normal xyz; w: the uint bits of the index of the node after the subtree, so a leaf has skip = k + 1).
// The same memory layout as ml::MicroNode (engine/passes/micro/PointHierarchy.h).
#include "shared/Bindings.h"
#include "shared/Interop.h"

// Threads per work group of the traversal (x: subtree roots; y: VPLs).
#define ML_MICRO_GROUP 64
// A leaf disc wider than this many texels (radius) is splatted over this radius only (the rest is left to
// pull-push): bounds one invocation's work when a VPL sits next to a surface.
#define ML_MICRO_MAX_SPLAT_RADIUS 8

// Leaves and cut nodes whose centre lies within this sine of elevation of the VPL's surface plane are not splatted:
// the VPL's own surface (and its tessellation's rounding) lies there, and it occludes nothing above the plane.
#define ML_MICRO_MIN_ELEVATION 0.002

ML_GPU_BEGIN
struct MicroNodeGpu {
  vec4 sphere;      // xyz: centre (m); w: radius (m)
  vec4 normalSkip;  // xyz: leaf disc normal (0 for inner nodes); w: uint bits of skip
};
#ifdef __cplusplus
static_assert(sizeof(MicroNodeGpu) == 2 * 16, "MicroNodeGpu must match std430");
#endif
ML_GPU_END
