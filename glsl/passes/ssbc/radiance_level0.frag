#version 450 core
// Level 0 of the radiance pyramid: dA · L_prev per pixel. L_prev is the previous iteration's result, or for the
// first iteration T L_e + T_b L^ (direct light from spot lights and emitters + bounded indirect: the sum of the
// inputs).
#include "shared/Ssbc.h"

layout(binding = ML_UNIT_SSBC_AREA) uniform sampler2D uArea;
layout(binding = ML_UNIT_SSBC_INPUT) uniform sampler2D uInput0;
layout(binding = ML_UNIT_SSBC_INPUT + 1) uniform sampler2D uInput1;
layout(binding = ML_UNIT_SSBC_INPUT + 2) uniform sampler2D uInput2;
uniform int uInputs;  // 1, 2 or 3
uniform ivec2 uSize;
layout(location = 0) out vec4 oRadiance;  // rgb: dA · L (W/sr)

void main() {
  ivec2 pixel = ivec2(gl_FragCoord.xy);
  oRadiance = vec4(0.0);
  if (any(greaterThanEqual(pixel, uSize))) return;
  float area = texelFetch(uArea, pixel, 0).w;
  vec3 l = texelFetch(uInput0, pixel, 0).rgb;
  if (uInputs > 1) l += texelFetch(uInput1, pixel, 0).rgb;
  if (uInputs > 2) l += texelFetch(uInput2, pixel, 0).rgb;
  oRadiance = vec4(area * l, 0.0);
}
