#version 450 core
// ssbc.scale s > 1: one iteration from the low-resolution grid to the pixels. A pixel interpolates the integral
// (before ρ/π) of the 2×2 nearest low-resolution receivers that lie on its own surface (normal within
// ssbc.smooth_normal_tolerance_deg of the pixel's, position within ssbc.smooth_depth_tolerance × its view depth of
// the pixel's tangent plane), with tent weights from their actual offsets (bilinear on the regular grid), then
// multiplies by its own ρ/π. A pixel integrates at itself, as scale 1 does, where a pixel within ssbc.scale_band
// pixels of it lies on another surface or sees nothing (the compensation peaks at a crease, and the second
// iteration gathers that peak: extrapolated from receivers farther away it loses a tenth to half of its energy),
// where the receivers on its surface hold less than ssbc.scale_coverage of its bilinear weight on the regular grid
// (the others lie on another surface or are missing; 1: wherever one of them does), or where the receivers'
// values differ by more than ssbc.scale_refine of the largest. The heat map takes the nearest receiver's
// statistics (or the pixel's own, B = 1).
#include "common/compact.glsl"
#include "passes/ssbc/integrate.glsl"
#include "passes/ssbc/receiver.glsl"

layout(binding = ML_UNIT_SOURCE_2) uniform sampler2D uLowRadiance;  // integrate.frag at low resolution
layout(binding = ML_UNIT_SSBC_INPUT) uniform sampler2D uLowStats;
uniform int uScale;
uniform float uCosNormalTolerance;
uniform float uDepthTolerance;
uniform float uRefine;  // ssbc.scale_refine
uniform float uCoverage;  // ssbc.scale_coverage
uniform int uBand;        // ssbc.scale_band

uniform int uListWidth;  // width of the compact target
uniform int uIteration;

layout(std430, binding = ML_BINDING_SSBC_LIST) buffer SsbcList {
  uint uListCount[ML_SSBC_MAX_ITERATIONS];
  uint uListEntries[];
};

layout(location = 0) out vec4 oRadiance;
layout(location = 1) out vec4 oStats;
layout(location = 2) out vec4 oPlace;  // rg: place in the compact target of a pixel that integrates at itself

// Whether pixel p sees a surface and lies on the same one as the pixel at x with normal n: its normal within
// ssbc.smooth_normal_tolerance_deg of n, its position within tolerance of the tangent plane at x.
bool onSurface(ivec2 p, vec3 x, vec3 n, float tolerance) {
  vec4 pp = texelFetch(uPosition, p, 0);
  return pp.w != 0.0 && dot(n, texelFetch(uNormal, p, 0).xyz) >= uCosNormalTolerance &&
         abs(dot(n, pp.xyz - x)) <= tolerance;
}

void main() {
  ivec2 pixel = ivec2(gl_FragCoord.xy);
  oRadiance = vec4(0.0, 0.0, 0.0, 1.0);
  oStats = vec4(0.0);
  oPlace = vec4(-1.0, 0.0, 0.0, 1.0);
  vec4 position = texelFetch(uPosition, pixel, 0);
  if (position.w == 0.0) return;
  vec3 x = position.xyz, n = texelFetch(uNormal, pixel, 0).xyz;
  float tolerance = uDepthTolerance * texelFetch(uViewDepth, pixel, 0).r;
  ivec2 low = textureSize(uLowRadiance, 0);
  ivec2 q0 = pixel / uScale;
  // The 2×2 receivers around the pixel: its own block's (at or before it) and the next ones (after it).
  vec3 sum = vec3(0.0);
  float weight = 0.0, bestDistance = 1e30;
  vec4 stats = vec4(0.0);
  float missing = 0.0;  // bilinear weight on the regular grid of the receivers not on the pixel's surface
  float lo = 1e30, hi = 0.0;
  for (int c = 0; c < 4; ++c) {
    ivec2 q = q0 + ivec2(c & 1, c >> 1);
    if (any(greaterThanEqual(q, low))) continue;  // past the image's last block
    // The tent of the block's regular receiver position: a block that weighs in there must have a usable receiver.
    vec2 regular = vec2(q * uScale - pixel) / float(uScale);
    float regularWeight = max(1.0 - abs(regular.x), 0.0) * max(1.0 - abs(regular.y), 0.0);
    ivec2 r = ssbcReceiver(q, uScale);
    vec2 offset = vec2(r - pixel) / float(uScale);
    float w = r.x < 0 ? 0.0 : max(1.0 - abs(offset.x), 0.0) * max(1.0 - abs(offset.y), 0.0);
    if (w <= 0.0) {
      missing += regularWeight;
      continue;
    }
    if (!onSurface(r, x, n, tolerance)) {
      missing += regularWeight;
      continue;
    }
    vec3 value = texelFetch(uLowRadiance, q, 0).rgb;
    float luminance = dot(value, vec3(0.2126, 0.7152, 0.0722));
    lo = min(lo, luminance);
    hi = max(hi, luminance);
    sum += w * value;
    weight += w;
    float d = dot(offset, offset);
    if (d < bestDistance) {
      bestDistance = d;
      stats = texelFetch(uLowStats, q, 0);
    }
  }
  vec3 albedo = texelFetch(uAlbedo, pixel, 0).rgb;
  // Near another surface (a crease, a silhouette) or the background: at itself.
  for (int dy = -uBand; dy <= uBand; ++dy) {
    for (int dx = -uBand; dx <= uBand; ++dx) {
      if (!onSurface(clamp(pixel + ivec2(dx, dy), ivec2(0), uSize - 1), x, n, tolerance)) missing = 2.0;
    }
  }
  // Interpolate (renormalised over the receivers on the pixel's surface) where those hold at least uCoverage of
  // the weight, and where they agree to within uRefine of the largest (the compensation rises steeply toward
  // creases). The regular weights sum to 1; the margin keeps uCoverage 1 exact against rounding.
  if (weight > 0.0 && missing <= 1.0 - uCoverage + 1e-6 && hi - lo <= uRefine * hi) {
    oRadiance = vec4(albedo * (sum / weight), 1.0);
    oStats = stats;
    return;
  }
  // Integrated at the pixel itself by integrate_list.frag over the compact list (every fragment busy; inline here
  // it would hold up every pixel that shares its SIMD group), then put in place by scatter.frag.
  uint i = atomicAdd(uListCount[uIteration], 1u);
  uListEntries[i] = uint(pixel.x) | (uint(pixel.y) << 16);
  oPlace = vec4(vec2(compactPlace(i, uListWidth)), 0.0, 1.0);
}
