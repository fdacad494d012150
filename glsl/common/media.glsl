#pragma once
// The medium's grid (media_grid): σ_t lookups, the ray's interval inside the grid, optical depth by marching with
// empty bricks skipped, and the Henyey–Greenstein phase function. CPU twins: engine/passes/common/MediaMath.h.
#include "common/math.glsl"
#include "shared/Media.h"

layout(std140, binding = ML_BINDING_MEDIUM) uniform MediumBlock { MediumGpu uMedium; };
layout(binding = ML_UNIT_MEDIA_DENSITY) uniform sampler3D uDensity;
layout(binding = ML_UNIT_MEDIA_MAJORANT) uniform sampler3D uMajorant;

// p(θ) = (1 − g²) / (4π (1 + g² − 2 g cos θ)^{3/2}); θ between the propagation directions.
float hgPhase(float cosTheta, float g) {
  float d = 1.0 + g * g - 2.0 * g * cosTheta;
  return (1.0 - g * g) / (4.0 * ML_PI * d * sqrt(max(d, 1e-12)));
}

vec3 mediumUvw(vec3 world) { return (uMedium.worldToUvw * vec4(world, 1.0)).xyz; }
// Explicit level 0: the texture has mips (media.coarse_level), and implicit derivatives between neighbouring
// pixels' ray samples mean nothing.
float sigmaTAt(vec3 world) { return textureLod(uDensity, mediumUvw(world), 0.0).r * uMedium.scaleGStep.x; }
// σ_t from mip level `lod` (box-filtered over 2^lod voxels a side).
float sigmaTCoarse(vec3 world, float lod) { return textureLod(uDensity, mediumUvw(world), lod).r * uMedium.scaleGStep.x; }
float voxelStep() { return uMedium.scaleGStep.z; }

// The part [t0, t1] of o + t d (t in the units of d) inside the grid's box; false when it misses.
bool mediumInterval(vec3 o, vec3 d, out float t0, out float t1) {
  vec3 uo = mediumUvw(o);
  vec3 ud = (uMedium.worldToUvw * vec4(d, 0.0)).xyz;
  vec3 inv = 1.0 / ud;  // ±inf on axis-parallel rays: the slab test still works
  vec3 a = (vec3(0.0) - uo) * inv, b = (vec3(1.0) - uo) * inv;
  vec3 lo = min(a, b), hi = max(a, b);
  t0 = max(max(lo.x, lo.y), lo.z);
  t1 = min(min(hi.x, hi.y), hi.z);
  return t1 > t0 && !isnan(t0) && !isnan(t1);
}

// The majorant brick of uvw is empty: where the march may jump to the brick's far side.
bool brickEmpty(vec3 uvw) {
  ivec3 brick = clamp(ivec3(floor(uvw * vec3(uMedium.gridSize.xyz))) / uMedium.gridSize.w, ivec3(0),
                      uMedium.bricks.xyz - 1);
  return texelFetch(uMajorant, brick, 0).r <= 0.0;
}

// Ray parameter where o + t d leaves the brick holding o + t d (world units of d).
float brickExit(vec3 o, vec3 d, float t) {
  vec3 uo = mediumUvw(o + t * d);
  vec3 ud = (uMedium.worldToUvw * vec4(d, 0.0)).xyz;
  vec3 brickSize = vec3(uMedium.gridSize.w) / vec3(uMedium.gridSize.xyz);
  vec3 cell = floor(uo / brickSize);
  vec3 next = (cell + step(vec3(0.0), ud)) * brickSize;
  vec3 dt = (next - uo) / ud;
  dt = mix(dt, vec3(1e30), lessThanEqual(abs(ud), vec3(1e-20)));
  return t + max(min(min(dt.x, dt.y), dt.z), 0.0) + 1e-6 * length(d);
}

// ∫ σ_t along o + t d for t in [ta, tb] (d unit length): midpoint rule with steps of `stepLength` (m), starting
// each sample `jitter` (0..1; 0.5: midpoints) of the way into its step, empty bricks skipped.
float opticalDepth(vec3 o, vec3 d, float ta, float tb, float stepLength, float jitter) {
  float t0, t1;
  if (!mediumInterval(o, d, t0, t1)) return 0.0;
  float a = max(ta, t0), b = min(tb, t1);
  float tau = 0.0;
  float t = a;
  for (int guard = 0; guard < 65536 && t < b; ++guard) {
    if (brickEmpty(mediumUvw(o + t * d))) {
      t = brickExit(o, d, t);
      continue;
    }
    float h = min(stepLength, b - t);
    float s = t + h * jitter;
    tau += sigmaTAt(o + s * d) * h;
    t += h;
  }
  return tau;
}

// exp(−∫ σ_t) from a to b through mip level `lod` with ML_VPL_TRANSMITTANCE_STEPS midpoint samples (the VPLs'
// short transmittance rays: VPL to receiver, compensation vertices). The samples are unrolled by hand: llvmpipe
// counts every loop iteration of an invocation against one limit (engine/gl/DriverQuirks.h), and these run inside
// the gathers' loops over VPLs. Segments that miss the grid's box cost one box test.
float coarseTransmittance(vec3 a, vec3 b, float lod) {
  vec3 ab = b - a;
  float len = length(ab);
  if (!(len > 0.0)) return 1.0;
  vec3 d = ab / len;
  float t0, t1;
  if (!mediumInterval(a, d, t0, t1)) return 1.0;
  float lo = max(t0, 0.0), hi = min(t1, len);
  if (!(hi > lo)) return 1.0;
  float h = (hi - lo) / float(ML_VPL_TRANSMITTANCE_STEPS);
  vec3 p = a + (lo + 0.5 * h) * d, s = h * d;
#define ML_COARSE_SAMPLE(k) sigmaTCoarse(p + float(k) * s, lod)
  float tau = ML_COARSE_SAMPLE(0) + ML_COARSE_SAMPLE(1) + ML_COARSE_SAMPLE(2) + ML_COARSE_SAMPLE(3) +
              ML_COARSE_SAMPLE(4) + ML_COARSE_SAMPLE(5) + ML_COARSE_SAMPLE(6) + ML_COARSE_SAMPLE(7);
#undef ML_COARSE_SAMPLE
  return exp(-tau * h);
}
