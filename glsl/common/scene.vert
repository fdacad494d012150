#version 450 core
// Scene vertices placed in world space (common/instances.glsl) through one view-projection; used by every pass
// that rasterises the scene with ordinary perspective (gbuffer, rsm).
#include "common/instances.glsl"

layout(location = 0) in vec3 aPosition;  // world space (static meshes) or object space (animated ones)
layout(location = 1) in vec3 aNormal;
layout(location = 2) in vec2 aUv;

uniform mat4 uViewProjection;

layout(location = 0) out vec3 vPosition;
layout(location = 1) out vec3 vNormal;
layout(location = 2) out vec2 vUv;

void main() {
  vPosition = instancePosition(aPosition);
  vNormal = instanceNormal(aNormal);
  vUv = aUv;
  gl_Position = uViewProjection * vec4(vPosition, 1.0);
}
