#version 450 core
// Bounded VPL gather (engine/README.md, Formulas), before the albedo: per pixel x, over surface, medium and emitter
// VPLs (the emitter VPLs' share of E_b goes to its own output: direct light from emitters),
//   E_b(x) = Σ_i Φ_i/π · min(G(x, y_i), b) · V(x, y_i) τ,   E_r(x) = Σ_i Φ_i/π · max(G − b, 0) · V τ,
// G = cos⁺θ_x cos⁺θ_i / ‖x − y_i‖²; a medium VPL adds Φ_i p(θ_i) cos⁺θ_x min(1/d², b) V τ (and its residual).
// τ: the medium's transmittance between VPL and receiver (1 without a medium). With interleaved sampling [Seg06]
// the pixel in block position s of a k×k block sums only VPLs i ≡ s (mod k²) and scales by k²; the resolve pass
// blurs the blocks back together.
// Hierarchical shading [NW10]: drawn once per level of the shading hierarchy at that level's size, shading only the
// texels hier_need.frag listed, at the block's mean position and normal, into a compact target (fragment i of the
// target shades the list's entry i; hier_scatter.frag puts the results back in place). Culling: the loop visits only the slots
// cull.comp kept for the texel's 16×16-pixel tile, in the same order (skipped slots add exactly zero).
#include "common/compact.glsl"
#include "common/frame.glsl"
#include "common/vpl_light.glsl"
#include "common/view.glsl"
#include "common/vpl_visibility.glsl"
#include "shared/Bindings.h"

layout(binding = ML_UNIT_GBUFFER_POSITION) uniform sampler2D uPosition;  // G-buffer, or the hierarchy's means
layout(binding = ML_UNIT_GBUFFER_NORMAL) uniform sampler2D uNormal;
layout(std430, binding = ML_BINDING_GATHER_CULL) readonly buffer CullBits { uint uCullBits[]; };
layout(std430, binding = ML_BINDING_GATHER_LIST) readonly buffer GatherList {  // hierarchical: the texels to shade
  uint uListCount[ML_GATHER_LIST_LEVELS];
  uint uListEntries[];
};

uniform int uCount;           // VPL slots in the list
uniform float uBound;         // b (1/m²); negative: no bound (b = ∞)
uniform int uInterleave;      // k
uniform int uLevel;           // hierarchical shading: the level shaded (texels of 2^L pixels); 0 otherwise
uniform int uHierarchical;    // 1: fragment i shades entry i of level uLevel's work list (mean position and normal)
uniform int uListWidth;       // hierarchical: width of the compact target
uniform int uCull;            // 1: loop over the VPL slots the tile's bit mask keeps (cull.comp)
uniform int uCullWords;       // words per tile
uniform int uCullTilesX;      // tiles per row
uniform int uCullTileShift;   // log2(tile size in texels of this level)

layout(location = 0) out vec4 oBounded;   // rgb: E_b (W/m², before ρ/π), already × k²; a: 1 where shaded
layout(location = 1) out vec4 oResidual;  // rgb: E_r; a: the fraction of this texel's VPL slots culled
layout(location = 2) out vec4 oEmitter;   // rgb: the part of E_b from emitter VPLs (direct light from emitters)

// Receivers nearer to a VPL than √this get nothing from it (m²); ManyLightMath.h kVplMinDistance2.
const float ML_VPL_MIN_DISTANCE2 = 1e-10;

// no: the normal the shadow lookups offset the receiver along (nx, or the geometric normal where nx points into
// the surface).
void gatherOne(int i, vec3 x, vec3 nx, vec3 no, inout vec3 bounded, inout vec3 residual, inout vec3 emitter) {
  VplGpu vpl = uVpls[i];
  if (vpl.positionBounce.w == 0.0) return;
  vec3 d = vpl.positionBounce.xyz - x;
  float d2 = dot(d, d);
  if (!(d2 > ML_VPL_MIN_DISTANCE2)) return;
  vec3 wi = d * inversesqrt(d2);
  float cosX = dot(nx, wi);
  if (cosX <= 0.0) return;
  // Surface VPL: e = Φ/π, kernel G = cos θ_x cos θ_i / d² (the bound applies to G). Medium VPL: e = Φ p(θ_i)
  // cos θ_x, kernel 1/d² (cosine and phase outside the bound).
  float kernel;
  vec3 e;
  if (vplInMedium(vpl)) {
    float intensity = mediumVplIntensity(vpl, -wi);
    if (intensity <= 0.0) return;
    kernel = 1.0 / d2;
    e = vpl.flux.rgb * (intensity * cosX);
  } else {
    float cosY = -dot(vpl.normal.xyz, wi);
    if (cosY <= 0.0) return;
    kernel = cosX * cosY / d2;
    e = vpl.flux.rgb * ML_INV_PI;
  }
  float v = vplVisibility(i, vpl, x, no);
  if (v <= 0.0) return;
  e *= v * vplTransmittance(i, vpl, x);
  vec3 b = e * (uBound < 0.0 ? kernel : min(kernel, uBound));
  if (vpl.flux.a == ML_VPL_EMITTER_TAG) {
    emitter += b;
  } else {
    bounded += b;
  }
  if (uBound >= 0.0) residual += e * max(kernel - uBound, 0.0);
}

// The geometric normal at texel p of level uLevel from its neighbours' positions (on each axis the nearer one, so
// an edge's far side does not count), facing the camera; nx where the neighbours give none.
vec3 geometricNormal(ivec2 p, vec3 x, vec3 nx) {
  ivec2 size = textureSize(uPosition, uLevel);
  vec3 axes[2];
  for (int a = 0; a < 2; ++a) {
    ivec2 step = a == 0 ? ivec2(1, 0) : ivec2(0, 1);
    vec4 lo = all(greaterThanEqual(p - step, ivec2(0))) ? texelFetch(uPosition, p - step, uLevel) : vec4(0.0);
    vec4 hi = all(lessThan(p + step, size)) ? texelFetch(uPosition, p + step, uLevel) : vec4(0.0);
    vec3 dlo = x - lo.xyz, dhi = hi.xyz - x;
    bool useLo = lo.w > 0.0 && (hi.w == 0.0 || dot(dlo, dlo) < dot(dhi, dhi));
    axes[a] = useLo ? dlo : hi.w > 0.0 ? dhi : vec3(0.0);
  }
  vec3 n = cross(axes[0], axes[1]);
  float len = length(n);
  if (!(len > 0.0)) return nx;
  n /= len;
  return dot(n, uView.positionNear.xyz - x) < 0.0 ? -n : n;
}

void main() {
  ivec2 pixel = ivec2(gl_FragCoord.xy);
  oBounded = vec4(0.0);
  oResidual = vec4(0.0);
  oEmitter = vec4(0.0);
  if (uHierarchical != 0) {
    uint id = compactIndex(pixel, uListWidth);
    if (id >= uListCount[uLevel]) return;
    uint entry = uListEntries[id];
    pixel = ivec2(int(entry & 0xffffu), int(entry >> 16));
  }
  vec4 position = texelFetch(uPosition, pixel, uLevel);
  if (position.w == 0.0) return;
  vec3 x = position.xyz;
  vec3 nx = texelFetch(uNormal, pixel, uLevel).xyz;
  // A shading normal can point into its surface (a vertex normal tilted far from the face, turned to the camera's
  // side by the two-sided rule): offset along it, every shadow lookup would start under the surface and see it.
  vec3 no = nx;
  vec3 ng = geometricNormal(pixel, x, nx);
  if (dot(nx, ng) < 0.0) no = ng;
  int k = uInterleave, kk = k * k;
  int subset = (pixel.x % k) + k * (pixel.y % k);
  vec3 bounded = vec3(0.0), residual = vec3(0.0), emitter = vec3(0.0);
  float culled = 0.0;
  if (uCull != 0) {
    // The same slots in the same order as the loop below, less those that cannot light this tile.
    ivec2 tile = pixel >> uCullTileShift;
    int base = (tile.y * uCullTilesX + tile.x) * uCullWords;
    int kept = 0;
    for (int w = 0; w < uCullWords; ++w) {
      uint mask = uCullBits[base + w];
      while (mask != 0u) {
        int i = 32 * w + findLSB(mask);
        mask &= mask - 1u;
        if (i % kk != subset) continue;
        ++kept;
        gatherOne(i, x, nx, no, bounded, residual, emitter);
      }
    }
    int slots = max((uCount - subset + kk - 1) / kk, 0);
    culled = slots > 0 ? 1.0 - float(kept) / float(slots) : 0.0;
  } else {
    for (int i = subset; i < uCount; i += kk) gatherOne(i, x, nx, no, bounded, residual, emitter);
  }
  float scale = float(kk);
  oBounded = vec4(bounded * scale, 1.0);
  oResidual = vec4(residual * scale, culled);
  oEmitter = vec4(emitter * scale, 1.0);
}
