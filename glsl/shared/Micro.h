#pragma once
// Micro-rendering [REGSKD10] (micro pass): the point hierarchy as the GPU reads it, and its constants (C++ and
// GLSL). Node k is a bounding sphere (centre xyz, radius w) and links (x: the leaf's index into the triangle buffer,
// ML_MICRO_INNER for an inner node; y: the surfaces' mean normal, octahedral in two snorm16; z: the float bits of the
// slab's half-thickness about the centre's plane along it; w: the index of the node after the subtree, so a leaf has
// skip = k + 1). Leaf
// j's sub-triangle is vec4s 3j..3j+2 of the triangle buffer (corners xyz). The same memory layout as ml::MicroNode
// (engine/passes/micro/PointHierarchy.h).
#include "shared/Bindings.h"
#include "shared/Interop.h"

// Threads per work group of the traversal (x: subtree roots; y: VPLs).
#define ML_MICRO_GROUP 64
// Links.x of an inner node.
#define ML_MICRO_INNER 0xFFFFFFFFu
// A node reaching further than this many texels from its centre is splatted over this reach only (the rest is left
// to pull-push): bounds one invocation's work when a VPL sits next to a surface.
#define ML_MICRO_MAX_SPLAT_RADIUS 8

// A node whose slab is at most this fraction of its radius thick is splatted as the disc of its radius in its plane,
// a thicker one as its sphere.
#define ML_MICRO_FLAT 0.1
// A thick node is splatted whole only when it spans at most this fraction of micro.cut (its sphere dilates what it
// holds: on cornell_dense's pebbles 0.5 took the energy from 0.946 to 0.987 of exact visibility).
#define ML_MICRO_THICK_CUT 0.5
// The texels tested around a node's centre: those whose centre is within its radius in texels times this (the map's
// distortion across it) on both axes.
#define ML_MICRO_WINDOW_MARGIN 1.1
// Leaves and cut nodes whose centre lies within this sine of elevation of the VPL's surface plane are not splatted:
// the VPL's own surface (and its tessellation's rounding) lies there, and it occludes nothing above the plane.
#define ML_MICRO_MIN_ELEVATION 0.002

// What micro-rendered RSMs (vpl_sample.bounce_visibility = micro) read per node, in a buffer of uvec4 at
// ML_BINDING_MICRO_BOUNCE_NODES (engine/passes/micro/MicroHierarchyGpu.h, packBounceNodes): x = packUnorm4x8(albedo
// rgb, 0) | (1: splat a thick node as its box, 0: as its sphere) << 24; y = packHalf2x16(the box's half-extent along
// the normal, coverage); z = the rectangle's tangent (octahedral); w = packHalf2x16(its half-extents along the tangent
// and along normal × tangent). A flat node is splatted as that rectangle, not its sphere's disc; a thick one as its
// box or its sphere, each texel kept only while a hash of (node, texel, salt) in [0, 1) is below its coverage (the
// fraction of rays through the shape that meet its surfaces): stochastic transparency for clusters with gaps.

ML_GPU_BEGIN
struct MicroNodeGpu {
  vec4 sphere;  // xyz: centre (m); w: radius (m)
  uvec4 links;  // x: leaf index (ML_MICRO_INNER: inner node); y: normal (octahedral); z: thickness bits; w: skip
};
#ifdef __cplusplus
static_assert(sizeof(MicroNodeGpu) == 2 * 16, "MicroNodeGpu must match std430");
#endif
ML_GPU_END
