#version 450 core
// Stores the linear distance to the light (m), so that the direct pass compares distances with a bias in metres.
layout(location = 0) in vec3 vPosition;
uniform vec3 uLightPosition;
layout(location = 0) out float oDistance;
void main() { oDistance = length(vPosition - uLightPosition); }
