#pragma once
// Shared by pull.frag and push.frag: a texel of a pyramid level as (depth, weight). The raw splat (level 0) holds
// depth only; a texel is valid there when something landed in it (depth below ML_ISM_EMPTY_DEPTH).
#include "shared/Ism.h"

vec2 levelTexel(sampler2D level, ivec2 p, bool depthOnly) {
  vec4 v = texelFetch(level, p, 0);
  if (depthOnly) return vec2(v.r, v.r < float(ML_ISM_EMPTY_DEPTH) ? 1.0 : 0.0);
  return v.rg;
}

// The weighted average of the valid values within ML_ISM_DEPTH_INTERVAL (relative) of the nearest; weight 0 when
// none is valid. IsmMath.h nearestClusterAverage() is the CPU twin.
vec2 nearestClusterAverage(vec4 depth, vec4 weight) {
  float nearest = 1e30;
  for (int k = 0; k < 4; ++k)
    if (weight[k] > 0.0) nearest = min(nearest, depth[k]);
  if (nearest == 1e30) return vec2(float(ML_ISM_EMPTY_DEPTH), 0.0);
  float limit = nearest * float(1.0 + ML_ISM_DEPTH_INTERVAL);
  float sum = 0.0, w = 0.0;
  for (int k = 0; k < 4; ++k)
    if (weight[k] > 0.0 && depth[k] <= limit) {
      sum += depth[k] * weight[k];
      w += weight[k];
    }
  return vec2(sum / w, w);
}

// The largest footprint among the values nearestClusterAverage() averaged (IsmMath.h clusterFootprint()).
float clusterFootprint(vec4 depth, vec4 weight, vec4 footprint) {
  float nearest = 1e30;
  for (int k = 0; k < 4; ++k)
    if (weight[k] > 0.0) nearest = min(nearest, depth[k]);
  float limit = nearest * float(1.0 + ML_ISM_DEPTH_INTERVAL);
  float f = 0.0;
  for (int k = 0; k < 4; ++k)
    if (weight[k] > 0.0 && depth[k] <= limit) f = max(f, footprint[k]);
  return f;
}
