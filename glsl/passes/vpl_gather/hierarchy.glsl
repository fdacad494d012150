#pragma once
// The shading hierarchy of vpl_gather (hierarchical shading [NW10], passes/vpl_gather/GatherHierarchy.h). Level L
// has one texel per 2^L × 2^L block of pixels (level 0 = the pixels); the pyramid is padded to a multiple of 2^top
// pixels, and padding pixels count as absent (neither geometry nor background).
#include "shared/Bindings.h"

uniform ivec2 uImageSize;  // pixels

// Pixels of the image inside texel t of level l (0 for padding texels).
int pixelsInBlock(ivec2 t, int l) {
  ivec2 lo = t << l, hi = min((t + 1) << l, uImageSize);
  ivec2 n = max(hi - lo, ivec2(0));
  return n.x * n.y;
}

// A block all of whose in-image pixels are geometry (w of the position pyramid counts them).
bool fullBlock(ivec2 t, int l, vec4 position) {
  int n = pixelsInBlock(t, l);
  return n > 0 && position.w >= float(n) - 0.5;
}

// The normal-cone half-angle that marks a block holding a discontinuity (or background): larger than any angle.
const float ML_GATHER_EDGE_ANGLE = 4.0;
