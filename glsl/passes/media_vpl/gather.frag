#version 450 core
// media_vpl at 1/uScale of the screen: each texel marches the camera ray through the centre of its block's
// middle pixel to the first surface, and at every step adds the VPLs' bounded (and residual) in-scattering:
//   L_b = ∫ T_cam(t) σ_s(t) S_b(t) dt   (inscatter.glsl), with the energy-conserving steps of media_single.
// a of the bounded output: the ray's length to the surface (the upsample's depth test).
#include "common/view.glsl"
#include "passes/media_vpl/inscatter.glsl"
#include "passes/media_vpl/march.glsl"

layout(binding = ML_UNIT_GBUFFER_POSITION) uniform sampler2D uPosition;
uniform int uScale;        // screen pixels a low-resolution texel side
uniform int uInterleave;   // k: texels in k×k blocks gather 1/k² of the VPL slots each
uniform float uStep;       // voxels
uniform int uJitter;       // 1: jittered start per texel

layout(location = 0) out vec4 oBounded;   // rgb: L_b; a: ray length (m), ML_MEDIA_VPL_NO_SURFACE without a surface
layout(location = 1) out vec4 oResidual;  // rgb: L_r

void main() {
  ivec2 texel = ivec2(gl_FragCoord.xy);
  CameraRay ray = lowResolutionRay(texel, uScale, uPosition);
  int k = uInterleave;
  int subset = (texel.x % k) + k * (texel.y % k);
  float jitter = uJitter != 0 ? mediaHash(texel, uView.sizeFrameSeed.w) : 0.5;
  vec3 bounded = vec3(0.0), residual = vec3(0.0);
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
        vec3 sb, sr;
        vplInScattered(x, ray.direction, subset, k * k, sb, sr);
        vec3 w = transmittance * absorbed * uMedium.albedo.rgb;
        bounded += w * sb;
        residual += w * sr;
        transmittance *= 1.0 - absorbed;
      }
      t += h;
    }
  }
  oBounded = vec4(bounded, ray.surface ? ray.length : ML_MEDIA_VPL_NO_SURFACE);
  oResidual = vec4(residual, 1.0);
}
