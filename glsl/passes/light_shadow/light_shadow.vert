#version 450 core
#include "common/instances.glsl"
layout(location = 0) in vec3 aPosition;
uniform mat4 uLightViewProjection;
layout(location = 0) out vec3 vPosition;
void main() {
  vPosition = instancePosition(aPosition);
  gl_Position = uLightViewProjection * vec4(vPosition, 1.0);
}
