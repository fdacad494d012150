#pragma once
// Constants of screen-space bias compensation (ssbc) shared by C++ and GLSL.
#include "shared/Bindings.h"

// Integrators (ssbc.integrator).
#define ML_SSBC_BRUTE 0
#define ML_SSBC_HIERARCHICAL 1
// Depth of the per-pixel traversal stack of the hierarchical integrator: the start holds at most 5×5 nodes and
// each refinement replaces one node by four (the stack grows by 3 per level descended).
#define ML_SSBC_STACK 64
// Replaying the first iteration's patches in the later ones (ssbc.iterations > 1, hierarchical integrator):
// the traversal depends on the geometry only, so a receiver's patches and their weights max(G − b, 0) are the
// same in every iteration; only the radiance pyramid changes. Each receiver reserves this many pool entries;
// one with more patches, or that finds the pool full, traverses again in the later iterations.
#define ML_SSBC_PATCH_CAP 256
#define ML_SSBC_PATCH_VALID 0x80000000u
// Patch-cache modes of one integration draw.
#define ML_SSBC_PATCHES_OFF 0
#define ML_SSBC_PATCHES_RECORD 1
#define ML_SSBC_PATCHES_REPLAY 2
// Binding points: shared/Bindings.h.
