#pragma once
// The weight pyramids of vpl_sample in one storage buffer: per layer, level 0 (uPyramidSize² values, row-major)
// then each coarser level (a quarter of the previous), level k+1 holding the sums of 2×2 texels of level k.
// The CPU twin is WeightPyramid in ManyLightMath.h.
#include "shared/Vpl.h"

#ifdef ML_WEIGHTS_WRITABLE
layout(std430, binding = ML_BINDING_VPL_WEIGHTS) buffer WeightBuffer { float uWeights[]; };
#else
layout(std430, binding = ML_BINDING_VPL_WEIGHTS) readonly buffer WeightBuffer { float uWeights[]; };
#endif

uniform int uPyramidSize;  // level-0 width (power of two >= the RSM resolution)
uniform int uLevels;       // log2(uPyramidSize) + 1

int levelOffset(int level) {
  // Σ_{k<level} (size >> k)² = (4/3)(size² − (size >> level)²) for a power of two.
  int s = uPyramidSize, f = uPyramidSize >> level;
  return (4 * (s * s - f * f)) / 3;
}
int layerStride() { return levelOffset(uLevels - 1) + 1; }
int weightIndex(int layer, int level, ivec2 t) {
  return layer * layerStride() + levelOffset(level) + t.y * (uPyramidSize >> level) + t.x;
}
