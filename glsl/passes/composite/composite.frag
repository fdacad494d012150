#version 450 core
// combined = emission + T_cam · (direct + emitter_direct + indirect + compensation) + media, media = single + multiple
// scattering + its compensation. Absent terms are zero and an absent T_cam is one (uPresent, shared/Composite.h).
#include "shared/Bindings.h"
#include "shared/Composite.h"

layout(location = 0) in vec2 vUv;
layout(binding = ML_UNIT_GBUFFER_POSITION) uniform sampler2D uCoverage;  // gbuffer.position, w = coverage
layout(binding = ML_UNIT_COMPOSITE_EMISSION) uniform sampler2D uEmission;
layout(binding = ML_UNIT_COMPOSITE_DIRECT) uniform sampler2D uDirect;
layout(binding = ML_UNIT_COMPOSITE_EMITTER_DIRECT) uniform sampler2D uEmitterDirect;
layout(binding = ML_UNIT_COMPOSITE_INDIRECT) uniform sampler2D uIndirect;
layout(binding = ML_UNIT_COMPOSITE_COMPENSATION) uniform sampler2D uCompensation;
layout(binding = ML_UNIT_COMPOSITE_TRANSMITTANCE) uniform sampler2D uTransmittance;
layout(binding = ML_UNIT_COMPOSITE_MEDIA_SINGLE) uniform sampler2D uMediaSingle;
layout(binding = ML_UNIT_COMPOSITE_MEDIA_MULTIPLE) uniform sampler2D uMediaMultiple;
layout(binding = ML_UNIT_COMPOSITE_MEDIA_COMPENSATION) uniform sampler2D uMediaCompensation;
uniform int uPresent;  // ML_COMPOSITE_* bits of the terms the frame has
layout(location = 0) out vec4 oCombined;

vec3 term(sampler2D s, int bit, ivec2 pixel) {
  return (uPresent & bit) != 0 ? texelFetch(s, pixel, 0).rgb : vec3(0.0);
}

void main() {
  ivec2 pixel = ivec2(gl_FragCoord.xy);
  vec3 emission = term(uEmission, ML_COMPOSITE_EMISSION, pixel);
  vec3 direct = term(uDirect, ML_COMPOSITE_DIRECT, pixel);
  vec3 emitterDirect = term(uEmitterDirect, ML_COMPOSITE_EMITTER_DIRECT, pixel);
  vec3 indirect = term(uIndirect, ML_COMPOSITE_INDIRECT, pixel);
  vec3 compensation = term(uCompensation, ML_COMPOSITE_COMPENSATION, pixel);
  vec3 media = term(uMediaSingle, ML_COMPOSITE_MEDIA_SINGLE, pixel);
  media += term(uMediaMultiple, ML_COMPOSITE_MEDIA_MULTIPLE, pixel);
  media += term(uMediaCompensation, ML_COMPOSITE_MEDIA_COMPENSATION, pixel);
  vec3 combined;
  if ((uPresent & ML_COMPOSITE_TRANSMITTANCE) != 0) {
    vec3 transmittance = texelFetch(uTransmittance, pixel, 0).rgb;
    combined = emission + transmittance * (direct + emitterDirect + indirect + compensation) + media;
  } else {
    // T_cam = 1: the same equation summed left to right (the order the frame had before media existed, so
    // scenes without media give the same bits).
    combined = emission;
    combined += direct;
    if ((uPresent & ML_COMPOSITE_EMITTER_DIRECT) != 0) combined += emitterDirect;
    combined += indirect;
    combined += compensation;
    combined += media;
  }
  oCombined = vec4(combined, texelFetch(uCoverage, pixel, 0).w);
}
