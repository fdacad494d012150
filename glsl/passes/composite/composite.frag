#version 450 core
// combined = emission + direct (+ the indirect terms later passes add): a sum of the radiance layers present.
#include "shared/Bindings.h"

#define ML_COMPOSITE_MAX_INPUTS 4
layout(location = 0) in vec2 vUv;
layout(binding = ML_UNIT_GBUFFER_POSITION) uniform sampler2D uCoverage;  // gbuffer.position, w = coverage
uniform sampler2D uInputs[ML_COMPOSITE_MAX_INPUTS];
uniform int uInputCount;
layout(location = 0) out vec4 oCombined;

void main() {
  ivec2 pixel = ivec2(gl_FragCoord.xy);
  vec3 sum = vec3(0.0);
  for (int i = 0; i < ML_COMPOSITE_MAX_INPUTS; ++i) {
    if (i < uInputCount) sum += texelFetch(uInputs[i], pixel, 0).rgb;
  }
  oCombined = vec4(sum, texelFetch(uCoverage, pixel, 0).w);
}
