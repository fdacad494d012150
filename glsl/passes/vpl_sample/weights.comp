#version 450 core
// Level 0 of the weight pyramids: per RSM texel, the sampling weight of vpl_sample.strategy:
// importance = mean of the flux's RGB (each VPL then carries the same mean flux), uniform = 1 for every texel
// that reflects any light. Texels of the padding beyond the RSM weigh 0.
#define ML_WEIGHTS_WRITABLE
#include "passes/vpl_sample/pyramid.glsl"
#include "shared/Bindings.h"

layout(local_size_x = 8, local_size_y = 8) in;
layout(binding = ML_UNIT_RSM_FLUX) uniform sampler2DArray uFlux;
uniform int uResolution;  // RSM texels a side
uniform int uUniform;     // 1: vpl_sample.strategy = uniform

void main() {
  ivec3 id = ivec3(gl_GlobalInvocationID);
  if (id.x >= uPyramidSize || id.y >= uPyramidSize) return;
  float w = 0.0;
  if (id.x < uResolution && id.y < uResolution) {
    vec3 flux = max(texelFetch(uFlux, id, 0).rgb, vec3(0.0));
    bool lit = any(greaterThan(flux, vec3(0.0)));
    w = uUniform != 0 ? (lit ? 1.0 : 0.0) : (flux.r + flux.g + flux.b) / 3.0;
  }
  uWeights[weightIndex(id.z, 0, id.xy)] = w;
}
