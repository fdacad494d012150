// The weight a further-bounce RSM's source VPL carries: 1 / the probability it was chosen among the previous
// bounce's VPLs. Sources picked evenly from N VPLs: N / sources (uSourceScale). Sources of a bounce sampled with
// proportional shares (vpl_sample.temporal = coherent, sample.comp): source l is its layer's first VPL and stands
// for all n_l of them, so it carries n_l (uShares, written by that bounce's sampling).
#include "shared/Bindings.h"

uniform float uSourceScale;
uniform int uSourceShare;  // the source's layer in the previous bounce's shares, or −1: uSourceScale
layout(std430, binding = ML_BINDING_VPL_SHARES) readonly buffer VplShares { float uShares[]; };

float sourceScale() { return uSourceShare >= 0 ? uShares[uSourceShare] : uSourceScale; }
