#version 450 core
// Compute splat -> texture: each texel's nearest depth from the atomicMin buffer, which is reset to empty for the
// next frame in the same pass.
#include "shared/Ism.h"

layout(std430, binding = ML_BINDING_ISM_DEPTH_BITS) buffer IsmDepthBits { uint uDepthBits[]; };
uniform int uAtlasWidth;  // texels
layout(location = 0) out vec4 oDepth;  // r: distance / far (ML_ISM_EMPTY_DEPTH where nothing landed)

void main() {
  ivec2 p = ivec2(gl_FragCoord.xy);
  int i = p.y * uAtlasWidth + p.x;
  oDepth = vec4(uintBitsToFloat(uDepthBits[i]), 0.0, 0.0, 1.0);
  uDepthBits[i] = floatBitsToUint(float(ML_ISM_EMPTY_DEPTH));
}
