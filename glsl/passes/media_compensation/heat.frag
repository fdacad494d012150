#version 450 core
// The compensation heat map: the share of the medium's VPL light that the compensation restores,
// media_compensation / (media_compensation + media_multiple), on the heat view's scale (R), and G = 0.
#include "shared/Bindings.h"
#include "shared/Views.h"

layout(binding = ML_UNIT_SOURCE) uniform sampler2D uCompensation;
layout(binding = ML_UNIT_SOURCE_2) uniform sampler2D uMultiple;
layout(location = 0) out vec4 oHeat;

float luminance(vec3 c) { return dot(c, vec3(0.2126, 0.7152, 0.0722)); }

void main() {
  ivec2 pixel = ivec2(gl_FragCoord.xy);
  float c = luminance(texelFetch(uCompensation, pixel, 0).rgb);
  float m = luminance(texelFetch(uMultiple, pixel, 0).rgb);
  float share = c + m > 0.0 ? clamp(c / (c + m), 0.0, 1.0) : 0.0;
  oHeat = vec4(share * ML_HEAT_MAP_FULL_SCALE, 0.0, 0.0, 1.0);
}
