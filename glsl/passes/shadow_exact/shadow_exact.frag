#version 450 core
// Linear distance from the VPL, over the far distance, as depth (the depth test keeps the nearest).
layout(location = 0) in vec3 vToPoint;
uniform float uFar;  // m
void main() { gl_FragDepth = clamp(length(vToPoint) / uFar, 0.0, 1.0); }
