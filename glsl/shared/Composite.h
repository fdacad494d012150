#pragma once
// The terms of composite's equation, as bits of its uPresent mask (a term whose bit is clear is absent: zero,
// or one for the transmittance). Shared by CompositePass.cpp and composite.frag.
#define ML_COMPOSITE_EMISSION 1
#define ML_COMPOSITE_DIRECT 2
#define ML_COMPOSITE_INDIRECT 4
#define ML_COMPOSITE_COMPENSATION 8
#define ML_COMPOSITE_TRANSMITTANCE 16
#define ML_COMPOSITE_MEDIA_SINGLE 32
#define ML_COMPOSITE_MEDIA_MULTIPLE 64
#define ML_COMPOSITE_MEDIA_COMPENSATION 128
#define ML_COMPOSITE_EMITTER_DIRECT 256
