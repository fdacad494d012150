#pragma once
// Virtual point lights (engine/README.md, Formulas) as written by vpl_sample and read by shadow_exact, vpl_gather and the
// viewer's VPL overlay: one std430 array of these in a shader storage buffer. Every member is a vec4, so std430
// and C++ agree without hidden padding; C++ static_asserts the size.
#include "shared/Bindings.h"
#include "shared/Interop.h"

// Most VPLs one frame may have (vpl_sample.count's upper limit; the buffers are sized for the count in use).
#define ML_MAX_VPLS 16384
// Most media VPLs (vpl_sample.media_count's upper limit): the random walks through the medium.
#define ML_MAX_MEDIA_VPLS (ML_MAX_VPLS / 2)
// Most emitter VPLs (emitters.count's upper limit): sampled on emissive triangles.
#define ML_MAX_EMITTER_VPLS ML_MAX_VPLS
// Slots of the VPL list: vpl_sample.count surface VPLs from the RSMs (bounce by bounce), emitters.count emitter VPLs,
// then two slots per walk VPL (a medium VPL emits into the whole sphere: one half per slot, so every slot has a
// hemisphere that the hemicube and paraboloid shadow maps cover; a surface vertex of a walk uses its first slot and
// leaves the second unused). passes/common/VplSlots.h.
#define ML_MAX_VPL_SLOTS (ML_MAX_VPLS + ML_MAX_EMITTER_VPLS + 2 * ML_MAX_MEDIA_VPLS)
// flux.a of an emitter VPL (surface VPLs from the RSMs carry their texel index >= 0, walk VPLs −1).
#define ML_VPL_EMITTER_TAG (-2.0)
// Most further-bounce reflective shadow maps (paraboloid, one per source VPL) per bounce.
#define ML_MAX_BOUNCE_SOURCES 256
// Faces of a VPL's exact shadow map: +Z (the normal) and the four side faces of the hemicube around it.
#define ML_VPL_SHADOW_FACES 5

ML_GPU_BEGIN
struct VplGpu {
  vec4 positionBounce;  // xyz: position (m); w: bounce / path vertex (1 = lit by a light directly, or on an emitter), 0 = unused
  vec4 normal;          // xyz: unit normal of the hemisphere the slot emits into; w: 0 = surface VPL (a cosine
                        // emitter, normal on the side the light came from), ±1 = one half of a medium VPL that emits
                        // Φ p(θ) with θ from its path's propagation direction normal.xyz · w
  vec4 flux;            // rgb: flux Φ_i (W); a: RSM texel index (surface VPLs from the RSMs), −1 for walk VPLs,
                        // ML_VPL_EMITTER_TAG (−2) for emitter VPLs (on an emissive triangle; positionBounce.w = 1)
};

#ifdef __cplusplus
static_assert(sizeof(VplGpu) == 3 * 16, "VplGpu must match std430");
#endif
ML_GPU_END
