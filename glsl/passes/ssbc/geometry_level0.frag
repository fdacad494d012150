#version 450 core
// Level 0 of the G-buffer pyramid: per pixel the area it stands for, dA = Ω_pixel t² / |cos θ_cam|, with
// Ω_pixel = s² cos³α (s: pixel size on the image plane at unit distance, α: the pixel ray's angle to the view
// axis); area-weighted position and normal; a smooth, covered leaf.
#include "passes/ssbc/ssbc.glsl"
#include "common/view.glsl"
#include "shared/Bindings.h"

layout(binding = ML_UNIT_GBUFFER_POSITION) uniform sampler2D uPosition;
layout(binding = ML_UNIT_GBUFFER_NORMAL) uniform sampler2D uNormal;
layout(binding = ML_UNIT_SOURCE) uniform sampler2D uViewDepth;
uniform float uPixelSize;  // s (unitless: image-plane units at distance 1 per pixel)
uniform ivec2 uSize;       // the G-buffer's size (the pyramid's level 0 may be padded beyond it)

layout(location = 0) out vec4 oArea;    // xyz: dA·position, w: dA (m²)
layout(location = 1) out vec4 oNormal;  // xyz: dA·normal, w: bounding radius of the patch (m)
layout(location = 2) out vec4 oShape;   // x: nearest view depth (m), y: thickness: largest distance of a point
                                        // from the mean plane (m), z: 1 if one smooth covered surface,
                                        // w: largest angle between a point's normal and the mean (rad)

void main() {
  ivec2 pixel = ivec2(gl_FragCoord.xy);
  oArea = vec4(0.0);
  oNormal = vec4(0.0);
  oShape = vec4(1e30, 0.0, 0.0, 0.0);
  if (any(greaterThanEqual(pixel, uSize))) return;
  vec4 position = texelFetch(uPosition, pixel, 0);
  if (position.w == 0.0) return;
  vec3 n = texelFetch(uNormal, pixel, 0).xyz;
  vec3 ray = position.xyz - uView.positionNear.xyz;
  float t = length(ray);
  vec3 dir = ray / t;
  float cosAlpha = max(dot(dir, uView.forwardFar.xyz), 1e-3);
  float cosTheta = max(abs(dot(n, dir)), ML_SSBC_MIN_COS_CAMERA);
  float area = uPixelSize * uPixelSize * cosAlpha * cosAlpha * cosAlpha * t * t / cosTheta;
  float depth = texelFetch(uViewDepth, pixel, 0).r;
  oArea = vec4(position.xyz * area, area);
  oNormal = vec4(n * area, 0.0);
  oShape = vec4(depth, 0.0, 1.0, 0.0);
}
