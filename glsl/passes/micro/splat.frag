#version 450 core
// Micro-rendering [REGSKD10], the cut traversal as fragment work (micro.traversal fragment): each VPL owns
// uRowsPerVpl rows of uGridColumns fragments, one per subtree root (root r at column r mod uGridColumns of its row
// r / uGridColumns); the fragment walks that subtree from the VPL as splat.comp's invocation (r, v) does
// (splat.glsl). It writes no colour (colour writes are off; the grid's target only sizes the rasterisation).
#include "passes/micro/splat.glsl"

uniform int uGridColumns;  // fragments a row
uniform int uRowsPerVpl;   // rows a VPL
uniform int uVplOffset;    // VPL of the grid's first rows

void main() {
  int row = int(gl_FragCoord.y);
  microSplatRoot(row % uRowsPerVpl * uGridColumns + int(gl_FragCoord.x), uVplOffset + row / uRowsPerVpl);
}
