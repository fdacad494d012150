#pragma once
// Camera rays of the media gathers at low resolution (media_vpl, media_compensation): the ray of a texel goes
// through the centre of the middle pixel of its uScale×uScale block and ends at that pixel's surface.
#include "common/hash.glsl"
#include "common/view.glsl"

// The a channel of a low-resolution texel whose ray meets no surface.
const float ML_MEDIA_VPL_NO_SURFACE = 1e30;

struct CameraRay {
  vec3 origin, direction;
  float length;  // to the surface, or ML_MEDIA_VPL_NO_SURFACE
  bool surface;
};

CameraRay lowResolutionRay(ivec2 texel, int scale, sampler2D position) {
  ivec2 size = ivec2(uView.sizeFrameSeed.xy);
  ivec2 pixel = min(texel * scale + scale / 2, size - 1);
  vec2 ndc = (vec2(pixel) + 0.5) / vec2(size) * 2.0 - 1.0;
  vec4 farPoint = uView.inverseViewProjection * vec4(ndc, 1.0, 1.0);
  CameraRay r;
  r.origin = uView.positionNear.xyz;
  r.direction = normalize(farPoint.xyz / farPoint.w - r.origin);
  vec4 p = texelFetch(position, pixel, 0);
  r.surface = p.w > 0.0;
  r.length = r.surface ? length(p.xyz - r.origin) : ML_MEDIA_VPL_NO_SURFACE;
  return r;
}

// A per-texel, per-seed value in [0, 1) (deterministic); `salt` gives independent values per texel. Nested PCG:
// a linear mix of the inputs fed to one integer hash left the compensation's random numbers of neighbouring salts
// correlated (its estimate moved by 20 % with the salt spacing).
float mediaHash(ivec2 texel, int seed, int salt) {
  uint h = pcgHash(uint(salt) + pcgHash(uint(seed) + pcgHash(uint(texel.y) + pcgHash(uint(texel.x)))));
  return float(h >> 8) / 16777216.0;
}
float mediaHash(ivec2 texel, int seed) { return mediaHash(texel, seed, 0); }
