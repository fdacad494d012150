#version 450 core
// Depth only: the rasteriser's depth (distance / far, from splat.vert) is what the atlas keeps.
void main() {}
