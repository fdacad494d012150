#version 450 core
// The low-resolution media gathers (media_vpl, media_compensation) brought to the screen: each pixel blends the
// low-resolution texels around it (bilinear between k×k box means, so every interleaved VPL subset counts once and
// nothing is constant over blocks), weighting down texels whose camera ray ends at another depth (a surface edge).
#include "common/view.glsl"
#include "passes/media_vpl/march.glsl"
#include "shared/Bindings.h"

layout(binding = ML_UNIT_GBUFFER_POSITION) uniform sampler2D uPosition;
layout(binding = ML_UNIT_SOURCE) uniform sampler2D uLowA;    // rgb: radiance; a: ray length
layout(binding = ML_UNIT_SOURCE_2) uniform sampler2D uLowB;  // rgb: radiance
uniform int uScale;
uniform int uInterleave;
uniform float uDepthTolerance;  // fraction of the ray length

layout(location = 0) out vec4 oA;
layout(location = 1) out vec4 oB;

float depthWeight(float a, float b) {
  return abs(a - b) <= uDepthTolerance * min(a, b) ? 1.0 : 1e-3;
}

void main() {
  ivec2 pixel = ivec2(gl_FragCoord.xy);
  ivec2 lowSize = textureSize(uLowA, 0);
  vec4 p = texelFetch(uPosition, pixel, 0);
  float length0 = p.w > 0.0 ? length(p.xyz - uView.positionNear.xyz) : ML_MEDIA_VPL_NO_SURFACE;
  // Low-resolution coordinates: texel i's ray goes through pixel i·s + s/2. The value is the bilinear blend of the
  // k×k box means at the two nearest box positions per axis (each box holds every interleaved VPL subset once):
  // texel j of the (k+1)-wide window weighs (1 − f) [j < k] + f [j > 0]; k = 1 is plain bilinear.
  vec2 q = (vec2(pixel) - float(uScale / 2)) / float(uScale) - 0.5 * float(uInterleave - 1);
  int k = uInterleave;
  ivec2 start = ivec2(floor(q));
  vec2 f = q - vec2(start);
  vec3 a = vec3(0.0), b = vec3(0.0);
  float total = 0.0;
  for (int j = 0; j <= k; ++j)
    for (int i = 0; i <= k; ++i) {
      ivec2 t = clamp(start + ivec2(i, j), ivec2(0), lowSize - 1);
      vec4 va = texelFetch(uLowA, t, 0);
      float wx = (i < k ? 1.0 - f.x : 0.0) + (i > 0 ? f.x : 0.0);
      float wy = (j < k ? 1.0 - f.y : 0.0) + (j > 0 ? f.y : 0.0);
      float w = wx * wy * depthWeight(va.a, length0);
      a += w * va.rgb;
      b += w * texelFetch(uLowB, t, 0).rgb;
      total += w;
    }
  float inv = total > 0.0 ? 1.0 / total : 0.0;
  oA = vec4(a * inv, 1.0);
  oB = vec4(b * inv, 1.0);
}
