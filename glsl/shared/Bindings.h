#pragma once
// Texture units used by the passes' shaders; one place so that no two inputs collide.
#define ML_UNIT_GBUFFER_POSITION 0
#define ML_UNIT_GBUFFER_NORMAL 1
#define ML_UNIT_GBUFFER_ALBEDO 2
#define ML_UNIT_GBUFFER_EMISSION 3
#define ML_UNIT_SHADOW_DISTANCE 4
#define ML_UNIT_ALBEDO_TEXTURE 5
#define ML_UNIT_SOURCE 6
#define ML_UNIT_SOURCE_2 7
#define ML_UNIT_COMPOSITE_FIRST 8  // 8..11: composite inputs
#define ML_UNIT_OCIO_FIRST 12      // 12..: OpenColorIO LUTs
// Units 16.. (GL 4.5 allows at least 80 combined units; no stage here samples more than 16 at once).
#define ML_UNIT_RSM_POSITION 16    // rsm.* or vpl_sample's bounce RSMs (array textures)
#define ML_UNIT_RSM_NORMAL 17
#define ML_UNIT_RSM_FLUX 18
#define ML_UNIT_VPL_SHADOW 19      // shadow_exact.atlas
#define ML_UNIT_GATHER_BOUNDED 20  // vpl_gather's raw (interleaved) sums
#define ML_UNIT_GATHER_RESIDUAL 21
