#pragma once
// Constants of screen-space bias compensation (ssbc) shared by C++ and GLSL.

// Integrators (ssbc.integrator).
#define ML_SSBC_BRUTE 0
#define ML_SSBC_HIERARCHICAL 1
// Depth of the per-pixel traversal stack of the hierarchical integrator: the start holds at most 5×5 nodes and
// each refinement replaces one node by four (the stack grows by 3 per level descended).
#define ML_SSBC_STACK 64
// Texture units of the pyramids (after the shared G-buffer units).
#define ML_UNIT_SSBC_AREA 22       // Σ dA·position, Σ dA
#define ML_UNIT_SSBC_NORMAL 23     // Σ dA·normal, bounding radius
#define ML_UNIT_SSBC_SHAPE 24      // min/max view depth, smooth flag, covered pixels
#define ML_UNIT_SSBC_RADIANCE 25   // Σ dA·L, -
#define ML_UNIT_SSBC_INPUT 26      // radiance inputs (26, 27)
