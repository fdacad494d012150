#version 450 core
// One coarser level of the weight pyramids: each value is the sum of its 2×2 children.
#define ML_WEIGHTS_WRITABLE
#include "passes/vpl_sample/pyramid.glsl"

layout(local_size_x = 8, local_size_y = 8) in;
uniform int uLevel;  // the level written (>= 1)

void main() {
  ivec3 id = ivec3(gl_GlobalInvocationID);
  int size = uPyramidSize >> uLevel;
  if (id.x >= size || id.y >= size) return;
  ivec2 c = id.xy * 2;
  int l = uLevel - 1;
  float s = uWeights[weightIndex(id.z, l, c)] + uWeights[weightIndex(id.z, l, c + ivec2(1, 0))] +
            uWeights[weightIndex(id.z, l, c + ivec2(0, 1))] + uWeights[weightIndex(id.z, l, c + ivec2(1, 1))];
  uWeights[weightIndex(id.z, uLevel, id.xy)] = s;
}
