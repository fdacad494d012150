#version 450 core
// Approximate bias compensation in the medium [ENSD12] (engine/README.md, Formulas), at the low resolution of
// media_vpl. The bound removes the part of the transport into a camera-ray sample x that comes from within the
// bounding radius r = 1/√b: (T_r S)(x) = ∫ p(θ_x) τ(x, y) σ_s(y) S(y → x) max(1 − b t², 0) dt dω over t < r
// (the kernel max(1/t² − b, 0) times the volume element t² dt dω). It is estimated by a new path vertex per
// iteration: its direction from the phase function (which cancels p(θ_x)), its distance from the truncated
// exponential of a locally homogeneous medium on [0, r] (the coarse grid along the direction inside the region,
// per segment or averaged: see newVertex; no rejection, no vertex outside it), no visibility test. S at a new vertex is what
// the bound leaves, T L_e + T_b L^: the spot lights' single scattering plus the VPLs' bounded light; each further
// iteration adds one more vertex within r of the last (T_r² S, T_r³ S, ...).
#include "common/view.glsl"
#include "passes/media_single/scatter.glsl"
#include "passes/media_vpl/inscatter.glsl"
#include "passes/media_vpl/march.glsl"

layout(binding = ML_UNIT_GBUFFER_POSITION) uniform sampler2D uPosition;
uniform int uScale;
uniform int uInterleave;
uniform float uStep;        // voxels
uniform int uJitter;
uniform int uIterations;    // 1 to ML_COMPENSATION_MAX_ITERATIONS

// media_compensation.iterations' upper limit (the course: two are enough for moderate bounds).
#define ML_COMPENSATION_MAX_ITERATIONS 4
uniform int uAverage;       // 1: transmittance to new vertices exp(−σ̄ t); 0: marched through the coarse grid
uniform float uMaxRadius;   // m: r when b is 0 (the scene's diameter)
uniform float uCompensationLod;  // mip level of the new vertices' segments (media_compensation.level)
uniform int uVplFraction;   // m: each new vertex sums 1/m of its texel's VPL subset (a different part per vertex)

layout(location = 0) out vec4 oRadiance;  // rgb: compensation; a: ray length
layout(location = 1) out vec4 oSecond;   // rgb: the second iteration's part of it

// e^x − 1 without the cancellation of small |x|.
float expm1Approx(float x) { return abs(x) < 1e-3 ? x * (1.0 + x * (0.5 + x / 6.0)) : exp(x) - 1.0; }

// A direction around `axis` with cos θ distributed as Henyey–Greenstein (pdf p(θ) per solid angle).
vec3 sampleHg(vec3 axis, float g, float u1, float u2) {
  float c;
  if (abs(g) < 1e-3) {
    c = 1.0 - 2.0 * u1;
  } else {
    float q = (1.0 - g * g) / (1.0 - g + 2.0 * g * u1);
    c = clamp((1.0 + g * g - q * q) / (2.0 * g), -1.0, 1.0);
  }
  float s = sqrt(max(1.0 - c * c, 0.0));
  float phi = 2.0 * ML_PI * u2;
  vec3 t, b;
  orthonormalFrame(axis, t, b);
  return normalize(s * cos(phi) * t + s * sin(phi) * b + c * axis);
}

// Sub-segments of the region along a new vertex's direction: the locally homogeneous medium it is sampled in.
#define ML_COMPENSATION_SEGMENTS 8

// One new vertex from x in direction `w` within r: returns its position and the weight
// τ(x, y) σ_s(y) (1 − b t²) / pdf(t) (rgb), zero where the region holds no medium. The medium along [0, r] is the
// coarse grid (media.coarse_level) sampled at the middles of ML_COMPENSATION_SEGMENTS equal segments:
// "march" (media_compensation.transmittance) keeps each segment's σ_t, so t is drawn with pdf σ_t(t) τ(t) /
// (1 − τ(r)) and the weight is α (1 − τ(r)) (1 − b t²) (CPU twin media::compensationSegmentDistance); "average" takes their mean σ̄ for the whole region (the
// course's averaged coefficients: the truncated exponential of CPU twin media::compensationDistance, tested in
// MediaCompensation.*), weight α (1 − e^{−σ̄ r}) (1 − b t²). Both are bounded by α: a point sample of the fine
// σ_s against a pdf from an average (the estimator's first form) made the layer's total vary 2.5x between seeds.
vec3 newVertex(vec3 x, vec3 w, float r, float u, out vec3 y) {
  float lod = uCompensationLod;
  float h = r / float(ML_COMPENSATION_SEGMENTS);
  float sigma[ML_COMPENSATION_SEGMENTS];
  float total = 0.0;
  for (int k = 0; k < ML_COMPENSATION_SEGMENTS; ++k) {
    sigma[k] = sigmaTCoarse(x + ((float(k) + 0.5) * h) * w, lod);
    total += sigma[k] * h;
  }
  y = x;
  if (!(total > 0.0)) return vec3(0.0);
  float t, mass;
  if (uAverage != 0) {
    float sigmaBar = total / r;
    mass = -expm1Approx(-total);  // 1 − e^{−σ̄ r}
    t = total > 1e-4 ? min(-log(max(1.0 - u * mass, 1e-30)) / sigmaBar, r) : u * r;
  } else {
    mass = -expm1Approx(-total);  // 1 − τ(r)
    // The optical depth the vertex lies at, then the segment that holds it.
    float target = total > 1e-4 ? -log(max(1.0 - u * mass, 1e-30)) : u * total;
    float before = 0.0;
    t = r;
    for (int k = 0; k < ML_COMPENSATION_SEGMENTS; ++k) {
      float od = sigma[k] * h;
      if (target <= before + od && od > 0.0) {
        t = (float(k) + clamp((target - before) / od, 0.0, 1.0)) * h;
        break;
      }
      before += od;
    }
  }
  y = x + t * w;
  float kernel = uBound > 0.0 ? max(1.0 - uBound * t * t, 0.0) : 1.0;
  return uMedium.albedo.rgb * (mass * kernel);
}

// What the bound leaves at y toward −d (per unit σ_s): the spot lights' single scattering and the VPLs' bounded light.
vec3 boundedSource(vec3 y, vec3 d, int subset, int stride) {
  vec3 sb, sr;
  vplInScattered(y, d, subset, stride, sb, sr);
  return sb + inScattered(y, d, 0, uSpotLightCount.x);
}

void main() {
  ivec2 texel = ivec2(gl_FragCoord.xy);
  CameraRay ray = lowResolutionRay(texel, uScale, uPosition);
  oRadiance = vec4(0.0, 0.0, 0.0, ray.surface ? ray.length : ML_MEDIA_VPL_NO_SURFACE);
  oSecond = vec4(0.0, 0.0, 0.0, 1.0);
  if (uBound < 0.0 || uIterations <= 0) return;  // b = ∞: nothing was clamped
  float r = uBound > 0.0 ? min(inversesqrt(uBound), uMaxRadius) : uMaxRadius;
  int k = uInterleave;
  int subset = (texel.x % k) + k * (texel.y % k);
  int seed = uView.sizeFrameSeed.w;
  float jitter = uJitter != 0 ? mediaHash(texel, seed) : 0.5;
  float g = uMedium.scaleGStep.y;
  vec3 radiance = vec3(0.0), second = vec3(0.0);
  float t0, t1;
  if (mediumInterval(ray.origin, ray.direction, t0, t1)) {
    float a = max(t0, 0.0), b = min(t1, ray.length);
    float transmittance = 1.0;
    float t = a;
    float stepLength = uStep * voxelStep();
    for (int guard = 0; guard < 4096 && t < b; ++guard) {
      if (brickEmpty(mediumUvw(ray.origin + t * ray.direction))) {
        t = brickExit(ray.origin, ray.direction, t);
        continue;
      }
      float h = min(stepLength, b - t);
      vec3 x = ray.origin + (t + h * jitter) * ray.direction;
      float sigmaT = sigmaTAt(x);
      if (sigmaT > 0.0) {
        float absorbed = 1.0 - exp(-sigmaT * h);
        // Iteration i adds a vertex within r of the last one; the light reaching a vertex from the next travels
        // along −w, so w ~ HG around the direction the light leaves along (the camera ray's d first). Each vertex
        // takes every (k² m)-th VPL slot from an offset of its own: over a ray's samples the texel's whole subset
        // is used, at 1/m of the cost per vertex (unbiased: scaled by the stride).
        int m = uVplFraction, stride = k * k * m;
        vec3 c = vec3(0.0), c2 = vec3(0.0), weight = vec3(1.0);
        vec3 from = x, axis = ray.direction;
        for (int it = 0; it < uIterations; ++it) {
          int salt = (guard * ML_COMPENSATION_MAX_ITERATIONS + it) * 4 + 1;
          vec3 w = sampleHg(axis, g, mediaHash(texel, seed, salt), mediaHash(texel, seed, salt + 1));
          vec3 y;
          vec3 f = newVertex(from, w, r, mediaHash(texel, seed, salt + 2), y);
          if (!any(greaterThan(f, vec3(0.0)))) break;
          weight *= f;
          int part = min(int(mediaHash(texel, seed, salt + 3) * float(m)), m - 1);
          vec3 add = weight * boundedSource(y, w, subset + k * k * part, stride);
          c += add;
          if (it == 1) c2 = add;
          from = y;
          axis = w;
        }
        vec3 w = transmittance * absorbed * uMedium.albedo.rgb;
        radiance += w * c;
        second += w * c2;
        transmittance *= 1.0 - absorbed;
      }
      t += h;
    }
  }
  oRadiance.rgb = radiance;
  oSecond.rgb = second;
}
