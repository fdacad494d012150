#version 450 core
// World-space scene vertices (meshes are baked at load time) through one view-projection; used by every pass
// that rasterises the scene with ordinary perspective (gbuffer, rsm).
layout(location = 0) in vec3 aPosition;  // world space (meshes are baked at load time)
layout(location = 1) in vec3 aNormal;
layout(location = 2) in vec2 aUv;

uniform mat4 uViewProjection;

layout(location = 0) out vec3 vPosition;
layout(location = 1) out vec3 vNormal;
layout(location = 2) out vec2 vUv;

void main() {
  vPosition = aPosition;
  vNormal = aNormal;
  vUv = aUv;
  gl_Position = uViewProjection * vec4(aPosition, 1.0);
}
