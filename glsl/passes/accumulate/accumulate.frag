#version 450 core
// render.samples: one term of the box filter's average, weight · source (added by blending into the accumulator),
// or (weight 1, no blending) the accumulator copied back into the layer's own texture.
#include "shared/Bindings.h"

layout(binding = ML_UNIT_SOURCE) uniform sampler2D uSource;
uniform float uWeight;
layout(location = 0) out vec4 oValue;

void main() { oValue = texelFetch(uSource, ivec2(gl_FragCoord.xy), 0) * uWeight; }
