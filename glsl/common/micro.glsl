#pragma once
// The point hierarchy of micro-rendering (shared/Micro.h) as the micro pass's and vpl_sample's traversals read it,
// and the tests both make on a node seen from a VPL. CPU twins: engine/passes/micro/MicroMath.h, PointHierarchy.h.
#include "common/ism.glsl"
#include "shared/Micro.h"

layout(std430, binding = ML_BINDING_MICRO_NODES) readonly buffer MicroNodes { MicroNodeGpu uNodes[]; };
layout(std430, binding = ML_BINDING_MICRO_FRONTIER) readonly buffer MicroFrontier { uint uFrontier[]; };

// PointHierarchy's packOctahedral, inverted.
vec3 unpackOctahedral(uint bits) {
  vec2 e = unpackSnorm2x16(bits);
  vec3 v = vec3(e, 1.0 - abs(e.x) - abs(e.y));
  float t = max(-v.z, 0.0);
  v.x += v.x >= 0.0 ? -t : t;
  v.y += v.y >= 0.0 ? -t : t;
  return normalize(v);
}

// Node (centre c in the VPL's frame, radius r, |c| = dist) skipped with its subtree: wholly below the VPL's surface,
// or in its own plane (no point of the slab above ML_MICRO_MIN_ELEVATION, so none of its leaves would be splatted).
bool microCulled(MicroNodeGpu node, vec3 c, float r, float dist, vec3 n) {
  if (c.z < -r) return true;
  if (c.z < r && dist > r) {
    float cosine = min(abs(dot(unpackOctahedral(node.links.y), n)), 1.0);
    float rise = c.z + r * sqrt(max(0.0, 1.0 - cosine * cosine)) + uintBitsToFloat(node.links.z) * cosine;
    if (rise <= ML_MICRO_MIN_ELEVATION * (dist - r)) return true;
  }
  return false;
}

// The cut a node must meet: a thick node (slab wider than ML_MICRO_FLAT of its radius) is splatted as its sphere,
// which dilates what it holds, so it must be ML_MICRO_THICK_CUT times smaller.
float microCutFor(MicroNodeGpu node, float r, float cut) {
  return uintBitsToFloat(node.links.z) > float(ML_MICRO_FLAT) * r ? float(ML_MICRO_THICK_CUT) * cut : cut;
}

// An inner node small enough to be splatted whole: its sphere spans at most `cut` texels of a `tile`-wide map at its
// nearest distance.
bool microSmall(vec3 c, float r, float dist, int tile, float cut) {
  return dist > r && 2.0 * r / ismTexelFootprint(dist - r, paraboloidFromDirection(c / dist), tile) <= cut;
}
