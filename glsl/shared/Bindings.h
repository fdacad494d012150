#pragma once
// Every binding point of every shader, in one table (C++ and GLSL include this; shaders say
// layout(binding = ML_...) on each sampler, image and block, so no binding is set by name and a shader reload
// keeps them). Units may be shared by passes that never run at once in one program; within one program no two
// names share a unit. The renderer undoes every binding after each pass, so nothing carries over between passes.

// ---- Uniform blocks (std140) ----
#define ML_BINDING_SPOT_LIGHTS 0  // SpotLightBlock (shared/Lights.h): uploaded once per frame by the renderer
#define ML_BINDING_VIEW 1         // ViewBlock (shared/View.h): the camera of the frame, uploaded once per frame

// ---- Shader storage blocks (std430) ----
#define ML_BINDING_VPLS 1           // vpl_sample.vpls (shared/Vpl.h)
#define ML_BINDING_VPL_WEIGHTS 2    // vpl_sample's weight pyramids
#define ML_BINDING_BOUNCE_POINTS 3  // vpl_sample's surface points (bounce_visibility = ism)
#define ML_BINDING_ISM_POINTS 6     // ism's point set
#define ML_BINDING_ISM_DEPTH_BITS 7 // ism's compute splat: one uint (float bits, atomicMin) per atlas texel
                                    // (micro's too: both passes never run in one frame; and vpl_sample's
                                    // micro-rendered bounce RSMs: nearest distance per texel of each layer)
#define ML_BINDING_MICRO_NODES 8    // micro's point hierarchy (shared/Micro.h)
#define ML_BINDING_MICRO_FRONTIER 9 // micro's subtree roots (uint node indices)
#define ML_BINDING_MICRO_TRIANGLES 10 // micro's leaf sub-triangles (three vec4 corners each)
#define ML_BINDING_INSTANCES 11     // GpuScene's per-mesh transforms (common/instances.glsl), bound by its draws
#define ML_BINDING_VPL_SHARES 12    // vpl_sample's VPLs per layer of the last shared bounce (float n_l, layerShares)
#define ML_BINDING_BOUNCE_MICRO_NODES 13 // vpl_sample's micro-rendered bounce RSMs: the node each texel sees
#define ML_BINDING_MICRO_BOUNCE_NODES 14 // the point hierarchy's node albedo and rectangle (shared/Micro.h)
#define ML_BINDING_BOUNCE_SOURCE_LIST 15 // vpl_sample's micro-rendered bounce RSMs: each layer's source VPL

// ---- Texture units ----
#define ML_UNIT_GBUFFER_POSITION 0
#define ML_UNIT_GBUFFER_NORMAL 1
#define ML_UNIT_GBUFFER_ALBEDO 2
#define ML_UNIT_GBUFFER_EMISSION 3
#define ML_UNIT_SHADOW_DISTANCE 4  // light_shadow.distance
#define ML_UNIT_ALBEDO_TEXTURE 5   // a material's base colour texture (GpuScene)
#define ML_UNIT_SOURCE 6           // a pass's generic 2D input (tonemap source, pull-push levels, depth)
#define ML_UNIT_SOURCE_2 7         // a second one (array sources of tonemap, coarser pull-push level)
// composite's named inputs (8..15), in the order of its equation.
#define ML_UNIT_COMPOSITE_EMISSION 8
#define ML_UNIT_COMPOSITE_DIRECT 9
#define ML_UNIT_COMPOSITE_INDIRECT 10
#define ML_UNIT_COMPOSITE_COMPENSATION 11
#define ML_UNIT_COMPOSITE_TRANSMITTANCE 12
#define ML_UNIT_COMPOSITE_MEDIA_SINGLE 13
#define ML_UNIT_COMPOSITE_MEDIA_MULTIPLE 14
#define ML_UNIT_COMPOSITE_MEDIA_COMPENSATION 15
#define ML_UNIT_COMPOSITE_EMITTER_DIRECT 16  // (composite binds no RSM)
// ssbc's sum of its iterations (8..11; ssbc and composite are different programs).
#define ML_UNIT_SSBC_ITERATION_FIRST 8
#define ML_SSBC_MAX_ITERATIONS 4
// tonemap's OpenColorIO LUTs (12..15 and on; tonemap binds no composite input).
#define ML_UNIT_OCIO_FIRST 12
#define ML_UNIT_RSM_POSITION 16  // rsm.* or vpl_sample's bounce RSMs (array textures)
#define ML_UNIT_RSM_NORMAL 17
#define ML_UNIT_RSM_FLUX 18
#define ML_UNIT_VPL_SHADOW 19      // shadow_exact.atlas
#define ML_UNIT_GATHER_BOUNDED 20  // vpl_gather's raw (interleaved) sums
#define ML_UNIT_GATHER_RESIDUAL 21
#define ML_UNIT_GATHER_EMITTER 16  // (vpl_gather's resolve binds no RSM)
// vpl_gather's shading hierarchy and tile culling (passes/vpl_gather/GatherHierarchy.h). The gather itself reads
// the hierarchy's positions and normals through the G-buffer units and its work list from an SSBO; the other units
// are bound by the hierarchy's own passes.
#define ML_UNIT_GATHER_LEVEL_POSITION 8  // mean position per block (xyz), geometry pixels (w)
#define ML_UNIT_GATHER_LEVEL_NORMAL 9    // mean unit normal (xyz), normal-cone half-angle in radians (w)
#define ML_UNIT_GATHER_SMOOTH 10         // 1 where a block and its 8 neighbours are one smooth surface
#define ML_UNIT_GATHER_FINAL 14          // smooth and not split by the refinement: pixels may stop at this level
#define ML_UNIT_GATHER_TILE_MIN 11       // per 16×16-pixel tile: position bounds min (xyz), geometry pixels (w)
#define ML_UNIT_GATHER_TILE_MAX 12       // position bounds max (xyz)
#define ML_UNIT_GATHER_TILE_CONE 13      // normal cone axis (xyz), cos of its half-angle (w)
#define ML_UNIT_GATHER_NEED 24           // where a level is shaded: the texel's place in the compact target; R < 0: not
#define ML_BINDING_GATHER_CULL 4         // SSBO: per tile, one bit per VPL slot that may light it
#define ML_BINDING_GATHER_LIST 5         // SSBO: per level the count of texels to shade, then their coordinates
#define ML_COMPACT_BLOCK 4  // work lists' compact targets: 4×4 fragment blocks of consecutive entries
                            // (common/compact.glsl); their width and height are multiples of it
#define ML_GATHER_LIST_LEVELS 8          // counts at the head of the list
#define ML_BINDING_SSBC_LIST 5           // SSBO (ssbc.scale > 1; the gather's list binding, another pass): per
                                         // iteration the count of pixels that integrate at themselves, then them
#define ML_BINDING_SSBC_PATCH_INDEX 16  // SSBO (ssbc.iterations > 1, hierarchical): per receiver slot where its
                                         // patches of the first iteration lie in the pool (base, count | valid)
#define ML_BINDING_SSBC_PATCH_POOL 17   // SSBO: a counter, then (node | level, weight) per patch
#define ML_UNIT_SSBC_AREA 22      // Σ dA·position, Σ dA
#define ML_UNIT_SSBC_NORMAL 23    // Σ dA·normal, bounding radius
#define ML_UNIT_SSBC_SHAPE 24     // min/max view depth, smooth flag, covered pixels
#define ML_UNIT_SSBC_RADIANCE 25  // Σ dA·L, -
#define ML_UNIT_SSBC_INPUT 26     // radiance inputs (26, 27, 28: ssbc binds no ISM atlas)
#define ML_UNIT_ISM_ATLAS 28      // ism.atlas in vpl_gather
// vpl_transmittance.a / .b in the VPL gathers (vpl_gather, media_vpl, media_compensation); only ssbc, which
// reads neither, uses these two units for its own textures.
#define ML_UNIT_VPL_TRANSMITTANCE_A 22
#define ML_UNIT_VPL_TRANSMITTANCE_B 23

// ---- Participating media (media_grid, avsm, media_single) ----
#define ML_BINDING_MEDIUM 2          // MediumBlock (shared/Media.h), written by media_grid
#define ML_UNIT_MEDIA_DENSITY 29     // media_grid.density (3D, density)
#define ML_UNIT_MEDIA_MAJORANT 30    // media_grid.majorant (3D, max density per brick)
#define ML_UNIT_AVSM 31              // avsm.nodes (2D array: (depth, T) node pairs)
