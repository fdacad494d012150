#version 450 core
// HDR -> display. Radiance-like sources go through the OpenColorIO display function injected before this file
// (ocioDisplay, generated from the in-code config); normals and depths are shown as false colour.
#include "shared/Bindings.h"

#include "shared/Views.h"

layout(location = 0) in vec2 vUv;
layout(binding = ML_UNIT_SOURCE) uniform sampler2D uSource;
layout(binding = ML_UNIT_SOURCE_2) uniform sampler2DArray uSourceArray;
uniform int uMode;
uniform float uExposureScale;  // 2^EV
uniform float uDepthScale;     // 1 / (the distance shown as white), 1/m
uniform float uHeatScale;      // 1 / (the samples per pixel at the top of the scale)
layout(location = 0) out vec4 oDisplay;

vec3 finite(vec3 v) { return vec3(isnan(v.x) || isinf(v.x) ? 0.0 : v.x, isnan(v.y) || isinf(v.y) ? 0.0 : v.y,
                                  isnan(v.z) || isinf(v.z) ? 0.0 : v.z); }

void main() {
  if (uMode == ML_VIEW_LIGHT_DISTANCE) {
    float d = texture(uSourceArray, vec3(vUv, 0.0)).r;
    oDisplay = vec4(vec3(clamp(d * uDepthScale, 0.0, 1.0)), 1.0);
    return;
  }
  if (uMode == ML_VIEW_ATLAS_DEPTH) {
    float d = texture(uSource, vUv).r;
    oDisplay = d >= 1.0 ? vec4(0.35, 0.0, 0.0, 1.0) : vec4(vec3(clamp(2.0 * d, 0.0, 1.0)), 1.0);
    return;
  }
  vec4 v = uMode == ML_VIEW_ARRAY_RADIANCE ? texture(uSourceArray, vec3(vUv, 0.0))
           : uMode == ML_VIEW_STRETCHED      ? texture(uSource, vUv)
                                              : texelFetch(uSource, ivec2(gl_FragCoord.xy), 0);
  if (uMode == ML_VIEW_ARRAY_RADIANCE) v.rgb = v.a > 0.0 ? v.rgb / v.a : vec3(0.0);
  vec3 rgb;
  if (uMode == ML_VIEW_NORMAL) {
    rgb = any(notEqual(v.xyz, vec3(0.0))) ? v.xyz * 0.5 + 0.5 : vec3(0.0);
  } else if (uMode == ML_VIEW_HEAT_MAP) {
    // Dark blue -> cyan -> yellow -> white with the sample count; a capped window is marked red.
    float t = clamp(v.r * uHeatScale, 0.0, 1.0);
    rgb = v.g > 0.0 ? vec3(1.0, 0.0, 0.0)
                    : clamp(vec3(3.0 * t - 1.0, 3.0 * t - 0.5, 0.3 + 1.5 * t - 2.0 * max(t - 0.6, 0.0) * 1.5), 0.0, 1.0);
    if (v.r <= 0.0 && v.g <= 0.0) rgb = vec3(0.0);
  } else if (uMode == ML_VIEW_LEVELS) {
    // Level 0 (full resolution) dark grey, then blue, green, yellow, red, magenta for levels 1..5 and on.
    const vec3 palette[6] = vec3[6](vec3(0.25), vec3(0.1, 0.3, 1.0), vec3(0.1, 0.8, 0.2), vec3(0.95, 0.85, 0.1),
                                    vec3(0.95, 0.2, 0.1), vec3(0.9, 0.2, 0.9));
    rgb = v.r < 0.0 ? vec3(0.0) : palette[clamp(int(v.r + 0.5), 0, 5)];
  } else if (uMode == ML_VIEW_DEPTH) {
    rgb = vec3(clamp(v.r * uDepthScale, 0.0, 1.0));
  } else {
    rgb = ocioDisplay(vec4(max(finite(v.rgb) * uExposureScale, vec3(0.0)), 1.0)).rgb;
  }
  oDisplay = vec4(clamp(finite(rgb), 0.0, 1.0), 1.0);
}
