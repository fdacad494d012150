#version 450 core
// Pass 1 of the imperfect RSM: each point adds (position, 1), (normal, 1) and (flux, 0) to its texel; the sampler
// reads position.xyz / position.w and the normalised normal (the triangle path writes w = 1 and unit normals).
layout(location = 0) in vec3 vPosition;
layout(location = 1) in vec3 vNormal;
layout(location = 2) in vec3 vFlux;
layout(location = 0) out vec4 oPosition;
layout(location = 1) out vec4 oNormal;
layout(location = 2) out vec4 oFlux;
void main() {
  oPosition = vec4(vPosition, 1.0);
  oNormal = vec4(vNormal, 1.0);
  oFlux = vec4(vFlux, 0.0);
}
