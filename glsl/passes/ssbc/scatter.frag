#version 450 core
// ssbc.scale > 1: one iteration's pixels, interpolated (upsample.frag) or, where upsample.frag listed them,
// integrated at themselves (integrate_list.frag, read back from the compact target).
#include "shared/Bindings.h"

layout(binding = ML_UNIT_SOURCE) uniform sampler2D uInterpolated;
layout(binding = ML_UNIT_SOURCE_2) uniform sampler2D uInterpolatedStats;
layout(binding = ML_UNIT_SSBC_INPUT) uniform sampler2D uPlace;
layout(binding = ML_UNIT_SSBC_AREA) uniform sampler2D uCompact;
layout(binding = ML_UNIT_SSBC_NORMAL) uniform sampler2D uCompactStats;

layout(location = 0) out vec4 oRadiance;
layout(location = 1) out vec4 oStats;

void main() {
  ivec2 pixel = ivec2(gl_FragCoord.xy);
  vec2 place = texelFetch(uPlace, pixel, 0).rg;
  if (place.r < 0.0) {
    oRadiance = texelFetch(uInterpolated, pixel, 0);
    oStats = texelFetch(uInterpolatedStats, pixel, 0);
  } else {
    oRadiance = texelFetch(uCompact, ivec2(place), 0);
    oStats = texelFetch(uCompactStats, ivec2(place), 0);
  }
}
