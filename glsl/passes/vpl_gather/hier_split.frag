#version 450 core
// Refinement by the light itself, after level l >= 1 is shaded: a smooth texel stays final (its pixels are
// interpolated at this level) unless the shaded irradiance around it is not close to linear. Per direction
// (horizontal, vertical, both diagonals) over the shaded neighbours on the texel's surface, the error that
// interpolating would make: with both, linear interpolation's |E₋ + E₊ − 2E| / 8 (a parabola through the three
// departs from the chord by 1/8 of the second difference at the midpoint); with one (the other side is another
// surface), half the first difference |E₁ − E| / 2, as a pixel there is extrapolated; luminance of E_b + emitter
// and of E_r separately. Any above uRefine × the texel's own value splits the texel: its pixels go to a finer
// level.
#include "common/view.glsl"
#include "passes/vpl_gather/hierarchy.glsl"

layout(binding = ML_UNIT_GATHER_LEVEL_POSITION) uniform sampler2D uLevelPosition;
layout(binding = ML_UNIT_GATHER_LEVEL_NORMAL) uniform sampler2D uLevelNormal;
layout(binding = ML_UNIT_GATHER_SMOOTH) uniform sampler2D uSmooth;
layout(binding = ML_UNIT_GATHER_BOUNDED) uniform sampler2D uBounded;
layout(binding = ML_UNIT_GATHER_RESIDUAL) uniform sampler2D uResidual;
layout(binding = ML_UNIT_GATHER_EMITTER) uniform sampler2D uEmitter;
uniform int uLevel;
uniform float uRefine;
uniform float uCosNormalTolerance;
uniform float uDepthTolerance;

layout(location = 0) out vec4 oFinal;

const vec3 kLuminance = vec3(0.2126, 0.7152, 0.0722);

// Luminance of (E_b + emitter, E_r) of a shaded neighbour on the surface (x, n); false when there is none.
bool sampleAt(ivec2 q, vec3 x, vec3 n, float tolerance, out vec2 v) {
  v = vec2(0.0);
  ivec2 size = textureSize(uBounded, uLevel);
  if (any(lessThan(q, ivec2(0))) || any(greaterThanEqual(q, size))) return false;
  vec4 b = texelFetch(uBounded, q, uLevel);
  if (b.a < 0.5) return false;
  if (dot(n, texelFetch(uLevelNormal, q, uLevel).xyz) < uCosNormalTolerance ||
      abs(dot(n, texelFetch(uLevelPosition, q, uLevel).xyz - x)) > tolerance)
    return false;
  v = vec2(dot(b.rgb + texelFetch(uEmitter, q, uLevel).rgb, kLuminance),
           dot(texelFetch(uResidual, q, uLevel).rgb, kLuminance));
  return true;
}

void main() {
  ivec2 t = ivec2(gl_FragCoord.xy);
  float smoothHere = texelFetch(uSmooth, t, uLevel).r;
  oFinal = vec4(smoothHere, 0.0, 0.0, 1.0);
  vec4 own = texelFetch(uBounded, t, uLevel);
  if (smoothHere < 0.5 || own.a < 0.5) return;
  vec3 x = texelFetch(uLevelPosition, t, uLevel).xyz, n = texelFetch(uLevelNormal, t, uLevel).xyz;
  float tolerance = uDepthTolerance * distance(x, uView.positionNear.xyz);
  vec2 v0 = vec2(dot(own.rgb + texelFetch(uEmitter, t, uLevel).rgb, kLuminance),
                 dot(texelFetch(uResidual, t, uLevel).rgb, kLuminance));
  vec2 limit = uRefine * max(v0, vec2(1e-6));
  const ivec2 directions[4] = ivec2[4](ivec2(1, 0), ivec2(0, 1), ivec2(1, 1), ivec2(1, -1));
  for (int k = 0; k < 4; ++k) {
    vec2 a, b;
    bool hasA = sampleAt(t + directions[k], x, n, tolerance, a);
    bool hasB = sampleAt(t - directions[k], x, n, tolerance, b);
    vec2 err = hasA && hasB ? abs(a + b - 2.0 * v0) * 0.125
               : hasA       ? abs(a - v0) * 0.5
               : hasB       ? abs(b - v0) * 0.5
                            : vec2(0.0);
    if (any(greaterThan(err, limit))) {
      oFinal = vec4(0.0, 0.0, 0.0, 1.0);
      return;
    }
  }
}
