#pragma once
// The scene's per-mesh transforms (GpuScene): animated meshes are stored in object space and placed here;
// static meshes are baked in world space and pass through unchanged (bit for bit).
#include "shared/Bindings.h"

layout(location = 3) in uint aInstance;  // the vertex's mesh

struct InstanceGpu {
  mat4 objectToWorld;
  mat4 normalToWorld;  // the cofactor of objectToWorld's 3×3 part (normals, then renormalised)
  ivec4 flags;         // x: 1 = transform
};
layout(std430, binding = ML_BINDING_INSTANCES) readonly buffer Instances { InstanceGpu uInstances[]; };

vec3 instancePosition(vec3 p) {
  if (uInstances[aInstance].flags.x == 0) return p;
  return (uInstances[aInstance].objectToWorld * vec4(p, 1.0)).xyz;
}

vec3 instanceNormal(vec3 n) {
  if (uInstances[aInstance].flags.x == 0) return n;
  vec3 w = mat3(uInstances[aInstance].normalToWorld) * n;
  float len = length(w);
  return len > 0.0 ? w / len : n;
}
