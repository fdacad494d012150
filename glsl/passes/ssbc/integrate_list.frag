#version 450 core
// ssbc.scale > 1: the pixels upsample.frag could not interpolate integrate at themselves, as integrate.frag does at
// scale 1; fragment i of the compact target takes entry i of the iteration's list (the rest return).
#include "common/compact.glsl"
#include "passes/ssbc/integrate.glsl"

uniform int uListWidth;
uniform int uIteration;
uniform uint uSlotBase;  // the patch index slot of pixel (0, 0); a row holds uSize.x

layout(std430, binding = ML_BINDING_SSBC_LIST) readonly buffer SsbcList {
  uint uListCount[ML_SSBC_MAX_ITERATIONS];
  uint uListEntries[];
};

layout(location = 0) out vec4 oRadiance;
layout(location = 1) out vec4 oStats;

void main() {
  ivec2 t = ivec2(gl_FragCoord.xy);
  oRadiance = vec4(0.0, 0.0, 0.0, 1.0);
  oStats = vec4(0.0);
  uint id = compactIndex(t, uListWidth);
  if (id >= uListCount[uIteration]) return;
  uint entry = uListEntries[id];
  ivec2 pixel = ivec2(int(entry & 0xffffu), int(entry >> 16));
  float samples, capped;
  vec3 sum = ssbcIntegrate(pixel, uSlotBase + uint(pixel.y) * uint(uSize.x) + uint(pixel.x), samples, capped);
  oRadiance = vec4(texelFetch(uAlbedo, pixel, 0).rgb * ML_INV_PI * sum, 1.0);
  oStats = vec4(samples, capped, 1.0, gSsbcVisits);  // B: integrated at the pixel itself
}
