#pragma once
// The VPL list (glsl/shared/Vpl.h) as a shader storage buffer. Read-only unless the including shader defines
// ML_VPLS_WRITABLE first (only vpl_sample writes it).
#include "shared/Vpl.h"

#ifdef ML_VPLS_WRITABLE
layout(std430, binding = ML_BINDING_VPLS) buffer VplBuffer { VplGpu uVpls[]; };
#else
layout(std430, binding = ML_BINDING_VPLS) readonly buffer VplBuffer { VplGpu uVpls[]; };
#endif
