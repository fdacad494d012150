#version 450 core
// Chooses VPL i of N (engine/README.md, Formulas): point i of a shifted Hammersley set is warped through the weight pyramids
// (first the layer by its total weight, then 2×2 children top-down), so texel p is chosen with probability
// P_p = w_p / W and the VPL carries Φ_i = Φ_p / (N P_p). The CPU twin is sampleTexel in ManyLightMath.h.
#define ML_VPLS_WRITABLE
#include "common/vpls.glsl"
#include "passes/vpl_sample/pyramid.glsl"
#include "shared/Bindings.h"
#define ML_SOURCES_WRITABLE
#include "passes/vpl_sample/source.glsl"

layout(local_size_x = 64) in;
layout(binding = ML_UNIT_RSM_POSITION) uniform sampler2DArray uPosition;
layout(binding = ML_UNIT_RSM_NORMAL) uniform sampler2DArray uNormal;
layout(binding = ML_UNIT_RSM_FLUX) uniform sampler2DArray uFlux;
uniform int uLayers;    // RSM layers sampled together
uniform int uCount;     // N: VPLs of this bounce
uniform int uFirst;     // index of the first of them in the VPL list
uniform int uBounce;    // 1 = lit by the spot lights
uniform vec2 uShift;    // Cranley–Patterson rotation (from vpl_sample.seed)
// 1: each layer gets a fixed share of the VPLs (ManyLightMath.h, layerStratum); 2: shares in proportion to the
// layers' weights, the first L VPLs one per layer (layerShares, sharedStratum), the next bounce's sources written
// to uSources (sharedSources)
uniform int uStratifyLayers;

// Largest float below 1: u stays in [0, 1) after rescaling.
const float ML_ONE_MINUS_EPSILON = 0.99999994;

float radicalInverse2(uint i) { return float(bitfieldReverse(i) >> 8u) * (1.0 / 16777216.0); }

// Splits u between weights w0 and w1; true for the second; u is rescaled into the chosen part.
bool warpSplit(inout float u, float w0, float w1) {
  float sum = w0 + w1;
  float p0 = sum > 0.0 ? w0 / sum : 0.5;
  bool second = u >= p0;
  u = second ? (u - p0) / (1.0 - p0) : u / p0;
  u = clamp(u, 0.0, ML_ONE_MINUS_EPSILON);
  return second;
}

// Descends layer `layer`'s pyramid from the top with u; returns the level-0 texel.
ivec2 descend(int layer, int top, vec2 u) {
  ivec2 t = ivec2(0);
  for (int level = top - 1; level >= 0; --level) {
    ivec2 c = t * 2;
    float w00 = uWeights[weightIndex(layer, level, c)];
    float w10 = uWeights[weightIndex(layer, level, c + ivec2(1, 0))];
    float w01 = uWeights[weightIndex(layer, level, c + ivec2(0, 1))];
    float w11 = uWeights[weightIndex(layer, level, c + ivec2(1, 1))];
    bool right = warpSplit(u.x, w00 + w01, w10 + w11);
    bool up = right ? warpSplit(u.y, w10, w11) : warpSplit(u.y, w00, w01);
    t = c + ivec2(right ? 1 : 0, up ? 1 : 0);
  }
  return t;
}

// The VPL at RSM texel (t, layer), its flux the texel's times `scale` (= W / (N w_p), or W_l / (n_l w_p)).
void writeVpl(inout VplGpu vpl, ivec2 t, int layer, float scale) {
  ivec3 texel = ivec3(t, layer);
  // Imperfect RSMs accumulate several points per texel: the mean position and normal (w counts them; the
  // triangle RSMs write w = 1 and unit normals).
  vec4 p = texelFetch(uPosition, texel, 0);
  vec3 nrm = texelFetch(uNormal, texel, 0).xyz;
  // (Left bit-exact when w = 1, so the triangle path's VPLs do not move by an ulp.)
  if (p.w != 1.0) {
    p.xyz /= max(p.w, 1e-30);
    nrm /= max(length(nrm), 1e-30);
  }
  vpl.positionBounce = vec4(p.xyz, float(uBounce));
  vpl.normal = vec4(nrm, 0.0);
  vec3 flux = texelFetch(uFlux, texel, 0).rgb * scale;
  int rsmSize = textureSize(uFlux, 0).x;
  vpl.flux = vec4(flux, float((layer * rsmSize + t.y) * rsmSize + t.x));
}

// Proportional shares (uStratifyLayers = 2), the same in every workgroup, in float in layerShares' order.
shared float sRem[ML_MAX_BOUNCE_SOURCES];
shared int sCount[ML_MAX_BOUNCE_SOURCES];
shared int sExtraFirst[ML_MAX_BOUNCE_SOURCES];
shared int sGiven;
shared int sParts[ML_MAX_BOUNCE_SOURCES];  // the next bounce's sources drawn from each layer
shared int sDonor[ML_MAX_BOUNCE_SOURCES];  // an unlit layer's source: the layer it is split from (−1: none)

const uint ML_R2_A1 = 3242174889u, ML_R2_A2 = 2447445414u;           // the plastic number's R2 steps, 2^-32 units
const uint ML_LAYER_B1 = 2654435769u, ML_LAYER_B2 = 1779033704u;     // per-layer offsets (golden ratio, √2 − 1)
vec2 layerSequencePoint(uint j, uint layer) {
  uvec2 b = uvec2(j * ML_R2_A1 + layer * ML_LAYER_B1, j * ML_R2_A2 + layer * ML_LAYER_B2);
  vec2 u = vec2(b >> 8u) * (1.0 / 16777216.0) + uShift;
  return u - floor(u);
}

void computeShares(int extras) {
  uint t = gl_LocalInvocationID.x;
  float sum = 0.0;
  for (int l = 0; l < uLayers; ++l) sum += uWeights[weightIndex(l, uLevels - 1, ivec2(0))];
  if (t == 0u) sGiven = 0;
  barrier();
  for (int l = int(t); l < uLayers; l += int(gl_WorkGroupSize.x)) {
    float w = uWeights[weightIndex(l, uLevels - 1, ivec2(0))];
    float rem = -1.0;
    int base = 0;
    if (w > 0.0 && sum > 0.0) {
      float q = float(extras) * w / sum;
      base = min(int(floor(q)), extras);
      rem = q - floor(q);
    }
    sRem[l] = rem;
    sCount[l] = base;
  }
  barrier();
  if (t == 0u) {
    int given = 0;
    for (int l = 0; l < uLayers; ++l) given += sCount[l];
    sGiven = given;
  }
  barrier();
  int k = extras - sGiven;
  for (int l = int(t); l < uLayers; l += int(gl_WorkGroupSize.x)) {
    float rem = sRem[l];
    if (rem < 0.0) continue;
    int rank = 0;
    for (int m = 0; m < uLayers; ++m) rank += (sRem[m] > rem || (sRem[m] == rem && m < l)) ? 1 : 0;
    sCount[l] += rank < k ? 1 : 0;  // extras for now; 1 + e below
  }
  barrier();
  if (t == 0u) {
    int next = 0;
    for (int l = 0; l < uLayers; ++l) {
      if (sRem[l] < 0.0) {
        sCount[l] = 0;
        sExtraFirst[l] = next;
        continue;
      }
      int e = min(sCount[l], extras - next);
      sCount[l] = 1 + e;
      sExtraFirst[l] = next;
      next += e;
    }
  }
  barrier();
  if (gl_WorkGroupID.x != 0u) return;
  // The next bounce's sources (workgroup 0 only): each lit layer's first VPL; an unlit layer's source goes to the
  // layer with the most VPLs per source so far, which it splits (its next VPL, each of its sources standing for
  // n_m / parts_m). In sharedSources' order.
  if (t == 0u) {
    for (int l = 0; l < uLayers; ++l) {
      sParts[l] = sCount[l] > 0 ? 1 : 0;
      sDonor[l] = -1;
    }
    for (int s = 0; s < uLayers; ++s) {
      if (sCount[s] > 0) continue;
      int best = -1;
      for (int m = 0; m < uLayers; ++m) {
        if (sParts[m] == 0 || sParts[m] >= sCount[m]) continue;
        if (best < 0 || sCount[m] * sParts[best] > sCount[best] * sParts[m]) best = m;
      }
      if (best < 0) break;
      sDonor[s] = best;
      sParts[best] += 1;
      sRem[s] = float(sParts[best] - 1);  // (free now) which of the donor's VPLs
    }
  }
  barrier();
  for (int s = int(t); s < uLayers; s += int(gl_WorkGroupSize.x)) {
    SourceEntry e;
    e.slot = s;
    e.scale = 0.0;
    if (sCount[s] > 0) {
      e.scale = float(sCount[s]) / float(sParts[s]);
    } else if (sDonor[s] >= 0) {
      int m = sDonor[s], j = int(sRem[s]);
      e.slot = uLayers + sExtraFirst[m] + j - 1;
      e.scale = float(sCount[m]) / float(sParts[m]);
    }
    uSources[s] = e;
  }
}

void main() {
  int i = int(gl_GlobalInvocationID.x);
  if (uStratifyLayers == 2) {
    computeShares(max(uCount - uLayers, 0));
    if (i >= uCount) return;
    VplGpu vpl;
    vpl.positionBounce = vec4(0.0);
    vpl.normal = vec4(0.0, 0.0, 1.0, 0.0);
    vpl.flux = vec4(0.0);
    int layer = -1, j = 0;
    if (i < uLayers) {
      layer = sCount[i] > 0 ? i : -1;
    } else {
      int e = i - uLayers;
      for (int l = 0; l < uLayers; ++l) {
        if (sCount[l] > 1 && e >= sExtraFirst[l] && e < sExtraFirst[l] + sCount[l] - 1) {
          layer = l;
          j = 1 + e - sExtraFirst[l];
          break;
        }
      }
    }
    if (layer >= 0) {
      int top = uLevels - 1;
      float w = uWeights[weightIndex(layer, top, ivec2(0))];
      ivec2 t = descend(layer, top, layerSequencePoint(uint(j), uint(layer)));
      float wp = uWeights[weightIndex(layer, 0, t)];
      if (wp > 0.0) writeVpl(vpl, t, layer, w / (float(sCount[layer]) * wp));
    }
    uVpls[uFirst + i] = vpl;
    return;
  }
  if (i >= uCount) return;
  vec2 u = vec2((float(i) + 0.5) / float(uCount), radicalInverse2(uint(i))) + uShift;
  u -= floor(u);

  VplGpu vpl;
  vpl.positionBounce = vec4(0.0);
  vpl.normal = vec4(0.0, 0.0, 1.0, 0.0);
  vpl.flux = vec4(0.0);

  int top = uLevels - 1;
  if (uStratifyLayers != 0) {
    // VPL i belongs to layer floor(i L / N); it is point j of that layer's n_l, warped through its pyramid alone.
    int layer = min((i * uLayers) / uCount, uLayers - 1);
    int firstOf = (layer * uCount + uLayers - 1) / uLayers;
    int nextOf = ((layer + 1) * uCount + uLayers - 1) / uLayers;
    int j = i - firstOf, n = nextOf - firstOf;
    vec2 v = vec2((float(j) + 0.5) / float(n), radicalInverse2(uint(j))) + uShift;
    v -= floor(v);
    float w = uWeights[weightIndex(layer, top, ivec2(0))];
    if (w > 0.0) {
      ivec2 t = descend(layer, top, v);
      float wp = uWeights[weightIndex(layer, 0, t)];
      if (wp > 0.0) writeVpl(vpl, t, layer, w / (float(n) * wp));
    }
    uVpls[uFirst + i] = vpl;
    return;
  }
  float total = 0.0;
  int lastLit = -1;
  for (int l = 0; l < uLayers; ++l) {
    float w = uWeights[weightIndex(l, top, ivec2(0))];
    total += w;
    if (w > 0.0) lastLit = l;
  }
  if (total > 0.0) {
    int layer = lastLit;
    float before = 0.0;
    for (int l = 0; l < uLayers; ++l) {
      float w = uWeights[weightIndex(l, top, ivec2(0))];
      if (w > 0.0 && u.x < (before + w) / total) {
        layer = l;
        break;
      }
      before += w;
    }
    float w = uWeights[weightIndex(layer, top, ivec2(0))];
    u.x = clamp((u.x - before / total) * total / w, 0.0, ML_ONE_MINUS_EPSILON);
    ivec2 t = descend(layer, top, u);
    float wp = uWeights[weightIndex(layer, 0, t)];
    if (wp > 0.0) writeVpl(vpl, t, layer, total / (float(uCount) * wp));
  }
  uVpls[uFirst + i] = vpl;
}
