#pragma once
// Lets one header declare a struct for both C++ (glm types, namespace ml::gpu) and GLSL.
// Wrap declarations in ML_GPU_BEGIN / ML_GPU_END.
#ifdef __cplusplus
#include <glm/glm.hpp>
#define ML_GPU_BEGIN      \
  namespace ml::gpu {     \
  using vec4 = glm::vec4; \
  using ivec4 = glm::ivec4; \
  using uvec4 = glm::uvec4; \
  using mat4 = glm::mat4;
#define ML_GPU_END }
#else
#define ML_GPU_BEGIN
#define ML_GPU_END
#endif
