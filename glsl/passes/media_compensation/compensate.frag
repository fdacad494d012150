#version 450 core
// Approximate bias compensation in the medium [ENSD12] (engine/README.md, Formulas), at the low resolution of
// media_vpl. The bound removes the part of the transport into a camera-ray sample x that comes from within the
// bounding radius r = 1/√b: (T_r S)(x) = ∫ p(θ_x) τ(x, y) σ_s(y) S(y → x) max(1 − b t², 0) dt dω over t < r
// (the kernel max(1/t² − b, 0) times the volume element t² dt dω). It is estimated by a new path vertex per
// iteration: its direction from the phase function (which cancels p(θ_x)), its distance from the truncated
// exponential of a locally homogeneous medium on [0, r] (σ̄: the mean σ_t of the coarse grid along the
// direction inside the region, so no rejection and no vertex outside it), transmittance marched through the
// coarse grid or exp(−σ̄ t) (media_compensation.transmittance), no visibility test. S at a new vertex is what
// the bound leaves, T L_e + T_b L^: the spot lights' single scattering plus the VPLs' bounded light; the second
// iteration adds one more vertex within r of the first (T_r² S).
#include "common/view.glsl"
#include "passes/media_single/scatter.glsl"
#include "passes/media_vpl/inscatter.glsl"
#include "passes/media_vpl/march.glsl"

layout(binding = ML_UNIT_GBUFFER_POSITION) uniform sampler2D uPosition;
uniform int uScale;
uniform int uInterleave;
uniform float uStep;        // voxels
uniform int uJitter;
uniform int uIterations;    // 1 or 2
uniform int uAverage;       // 1: transmittance to new vertices exp(−σ̄ t); 0: marched through the coarse grid
uniform float uMaxRadius;   // m: r when b is 0 (the scene's diameter)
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

// One new vertex from x in direction `w` within r (the distance: CPU twin media::compensationDistance, tested
// against the closed form in MediaCompensation.*): returns its position and the weight
// τ(x, y) σ_s(y) (1 − b t²) / pdf(t) (rgb), zero where y is outside the medium.
vec3 newVertex(vec3 x, vec3 w, float r, float u, out vec3 y) {
  float lod = uCoarseLod;
  float sigmaBar = 0.25 * (sigmaTCoarse(x + (0.125 * r) * w, lod) + sigmaTCoarse(x + (0.375 * r) * w, lod) +
                           sigmaTCoarse(x + (0.625 * r) * w, lod) + sigmaTCoarse(x + (0.875 * r) * w, lod));
  float t, invPdf;
  float sr = sigmaBar * r;
  if (sr > 1e-4) {
    float mass = -expm1Approx(-sr);  // 1 − e^{−σ̄ r}
    t = min(-log(max(1.0 - u * mass, 1e-30)) / sigmaBar, r);
    invPdf = mass / (sigmaBar * exp(-sigmaBar * t));
  } else {
    t = u * r;
    invPdf = r;
  }
  y = x + t * w;
  float sigmaT = sigmaTAt(y);
  if (!(sigmaT > 0.0)) return vec3(0.0);
  float tau = uAverage != 0 ? exp(-sigmaBar * t) : coarseTransmittance(x, y, lod);
  float kernel = uBound > 0.0 ? max(1.0 - uBound * t * t, 0.0) : 1.0;
  return uMedium.albedo.rgb * (sigmaT * tau * kernel * invPdf);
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
        int salt = guard * 8 + 1;
        // Iteration 1: y within r of x; the light reaching x from y travels along −w1, so w1 ~ HG around d.
        vec3 w1 = sampleHg(ray.direction, g, mediaHash(texel, seed, salt), mediaHash(texel, seed, salt + 1));
        vec3 y;
        vec3 f1 = newVertex(x, w1, r, mediaHash(texel, seed, salt + 2), y);
        vec3 c = vec3(0.0), c2 = vec3(0.0);
        // Each vertex takes every (k² m)-th slot from an offset of its own: over a ray's samples the texel's whole
        // subset is used, at 1/m of the cost per vertex (unbiased: scaled by the stride).
        int m = uVplFraction, stride = k * k * m;
        int part = min(int(mediaHash(texel, seed, salt + 6) * float(m)), m - 1);
        if (any(greaterThan(f1, vec3(0.0)))) {
          c = f1 * boundedSource(y, w1, subset + k * k * part, stride);
          if (uIterations >= 2) {
            vec3 w2 = sampleHg(w1, g, mediaHash(texel, seed, salt + 3), mediaHash(texel, seed, salt + 4));
            vec3 z;
            vec3 f2 = newVertex(y, w2, r, mediaHash(texel, seed, salt + 5), z);
            int part2 = min(int(mediaHash(texel, seed, salt + 7) * float(m)), m - 1);
            if (any(greaterThan(f2, vec3(0.0)))) c2 = f1 * f2 * boundedSource(z, w2, subset + k * k * part2, stride);
          }
        }
        vec3 w = transmittance * absorbed * uMedium.albedo.rgb;
        radiance += w * (c + c2);
        second += w * c2;
        transmittance *= 1.0 - absorbed;
      }
      t += h;
    }
  }
  oRadiance.rgb = radiance;
  oSecond.rgb = second;
}
