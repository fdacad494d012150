#pragma once
// Participating media shared by C++ and GLSL (engine/README.md, Formulas): the medium's uniform block (std140,
// every member a vec4, ivec4 or mat4) and the constants of the grid, the AVSM and the integrators.
#include "shared/Bindings.h"
#include "shared/Interop.h"

// Texels a side of a majorant brick (the max density over the brick and its one-texel apron).
#define ML_MEDIA_BRICK 8
// How surfaces and the medium see the medium's transmittance toward a light (media.transmittance).
#define ML_MEDIA_TRANSMITTANCE_NONE 0      // no medium
#define ML_MEDIA_TRANSMITTANCE_AVSM 1      // adaptive volumetric shadow maps
#define ML_MEDIA_TRANSMITTANCE_RAYMARCH 2  // march the shadow ray through the grid (the reference)
// Most (depth, transmittance) nodes per AVSM texel (avsm.nodes is 4, 8 or 16); two nodes per RGBA32F layer.
#define ML_AVSM_MAX_NODES 16
// Samples become candidate nodes only where the curve bends by more than this (transmittance) from the straight
// line through the skipped ones (passes/common/MediaMath.h: without it the least-area rule spends its nodes on the
// front of the curve).
#define ML_AVSM_SIMPLIFY_EPSILON 3e-5
// Samples of the coarse grid (media.coarse_level) along each VPL-to-receiver transmittance ray
// (glsl/common/media.glsl coarseTransmittance, unrolled: change both together).
#define ML_VPL_TRANSMITTANCE_STEPS 8
// media.vpl_transmittance = atlas: optical-depth nodes per texel of a VPL's transmittance tile, evenly spread over
// the texel ray's interval inside the grid's box (glsl/passes/vpl_transmittance/build.frag; two RGBA32F textures
// hold t0, t1 and these six).
#define ML_VPL_TRANSMITTANCE_NODES 6
// How the VPL gathers see the medium between a VPL and its receiver (media.vpl_transmittance).
#define ML_VPL_TRANSMITTANCE_NONE 0   // no medium
#define ML_VPL_TRANSMITTANCE_MARCH 1  // ML_VPL_TRANSMITTANCE_STEPS samples of the coarse grid per connection
#define ML_VPL_TRANSMITTANCE_ATLAS 2  // the vpl_transmittance atlas, bilinear between texels
// A node past the last one of a texel: its depth (m).
#define ML_AVSM_FAR 1e30

ML_GPU_BEGIN
struct MediumGpu {
  mat4 worldToUvw;  // world -> texture coordinates of media_grid.density (texel centres at (i + 0.5) / size)
  vec4 scaleGStep;  // x: σ_t per unit density (1/m); y: HG g; z: world length of one voxel (m, smallest axis); w: 0
  vec4 albedo;      // rgb: σ_s / σ_t
  ivec4 gridSize;   // xyz: density texels; w: ML_MEDIA_BRICK
  ivec4 bricks;     // xyz: majorant texels
};

#ifdef __cplusplus
static_assert(sizeof(MediumGpu) == 64 + 4 * 16, "MediumGpu must match std140");
#endif
ML_GPU_END
