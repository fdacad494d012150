#pragma once
// The source VPL of a further-bounce RSM and the weight it carries (1 / the probability it was chosen among the
// previous bounce's VPLs). Sources picked evenly from N VPLs: VPL uSourceVpl with weight N / sources (uSourceScale).
// Sources of a bounce sampled with proportional shares (vpl_sample.temporal = coherent, sample.comp): entry
// uSourceShare of the source table that bounce's sampling wrote (ManyLightMath.h, sharedSources): its VPL (the first
// of a source's VPLs; a split source's first few) counted from uSourceVpl, and its weight (the share it stands for).
// Read-only unless the including shader defines ML_SOURCES_WRITABLE first (only sample.comp writes it).
#include "shared/Bindings.h"

struct SourceEntry {
  int slot;     // the VPL, counted from the bounce's first
  float scale;  // the VPLs of its source it stands for
};
#ifdef ML_SOURCES_WRITABLE
layout(std430, binding = ML_BINDING_VPL_SHARES) writeonly buffer VplSources { SourceEntry uSources[]; };
#else
layout(std430, binding = ML_BINDING_VPL_SHARES) readonly buffer VplSources { SourceEntry uSources[]; };

uniform int uSourceVpl;    // the source's VPL, or (uSourceShare ≥ 0) the previous bounce's first VPL
uniform float uSourceScale;
uniform int uSourceShare;  // the source's entry in the previous bounce's source table, or −1

int sourceVpl() { return uSourceShare >= 0 ? uSourceVpl + uSources[uSourceShare].slot : uSourceVpl; }
float sourceScale() { return uSourceShare >= 0 ? uSources[uSourceShare].scale : uSourceScale; }
#endif
