#pragma once
// PCG's output permutation of one 32-bit state (Jarzynski and Olano, "Hash Functions for GPU Rendering", 2020). CPU
// twin: manylight::pcgHash (engine/passes/common/ManyLightMath.h).
uint pcgHash(uint v) {
  uint state = v * 747796405u + 2891336453u;
  uint word = ((state >> ((state >> 28u) + 4u)) ^ state) * 277803737u;
  return (word >> 22u) ^ word;
}
