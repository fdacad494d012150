#version 450 core
// Hierarchical shading's last step, per pixel: its level L is the coarsest whose block is final (smooth,
// hier_smooth.frag, and not split by hier_split.frag; 0 = the pixel itself); at L >= 1 the irradiance is
// interpolated bilinearly between the four nearest texels of the filled level 1 (hier_fill.frag: level L's shading
// carried down level by level) that lie on the pixel's surface (mean normal within the normal tolerance of the pixel's, mean
// position on its tangent plane within the depth tolerance × the view distance), weights renormalised over them;
// the pixel's own block is always one (it is smooth). Then L = ρ_x/π · E, as resolve.frag does.
#include "common/math.glsl"
#include "common/view.glsl"
#include "passes/vpl_gather/hierarchy.glsl"

layout(binding = ML_UNIT_GBUFFER_POSITION) uniform sampler2D uPosition;
layout(binding = ML_UNIT_GBUFFER_NORMAL) uniform sampler2D uNormal;
layout(binding = ML_UNIT_GATHER_LEVEL_POSITION) uniform sampler2D uLevelPosition;
layout(binding = ML_UNIT_GATHER_LEVEL_NORMAL) uniform sampler2D uLevelNormal;
layout(binding = ML_UNIT_GBUFFER_ALBEDO) uniform sampler2D uAlbedo;
layout(binding = ML_UNIT_GATHER_FINAL) uniform sampler2D uFinal;
layout(binding = ML_UNIT_GATHER_BOUNDED) uniform sampler2D uBounded;
layout(binding = ML_UNIT_GATHER_RESIDUAL) uniform sampler2D uResidual;
layout(binding = ML_UNIT_GATHER_EMITTER) uniform sampler2D uEmitter;
layout(binding = ML_UNIT_SOURCE) uniform sampler2D uFilledBounded;  // hier_fill.frag's pyramid (level 1 is read)
layout(binding = ML_UNIT_SOURCE_2) uniform sampler2D uFilledResidual;
layout(binding = ML_UNIT_GATHER_TILE_MIN) uniform sampler2D uFilledEmitter;
uniform int uTop;
uniform float uCosNormalTolerance;
uniform float uDepthTolerance;  // fraction of the view distance

layout(location = 0) out vec4 oIndirect;
layout(location = 1) out vec4 oResidual;
layout(location = 2) out vec4 oEmitter;
layout(location = 3) out vec4 oLevel;  // r: the level shaded at (-1 background); g: fraction of VPLs culled

void main() {
  ivec2 pixel = ivec2(gl_FragCoord.xy);
  oIndirect = vec4(0.0, 0.0, 0.0, 1.0);
  oResidual = vec4(0.0, 0.0, 0.0, 1.0);
  oEmitter = vec4(0.0, 0.0, 0.0, 1.0);
  oLevel = vec4(-1.0, 0.0, 0.0, 1.0);
  vec4 normal = texelFetch(uNormal, pixel, 0);
  if (normal.w == 0.0) return;
  int level = 0;
  for (int l = uTop; l >= 1; --l) {
    if (texelFetch(uFinal, pixel >> l, l).r > 0.5) {
      level = l;
      break;
    }
  }
  vec3 bounded = vec3(0.0), residual = vec3(0.0), emitter = vec3(0.0);
  ivec2 own = pixel >> level;
  if (level == 0) {
    bounded = texelFetch(uBounded, pixel, 0).rgb;
    residual = texelFetch(uResidual, pixel, 0).rgb;
    emitter = texelFetch(uEmitter, pixel, 0).rgb;
  } else {
    // Pixels at level >= 1 all interpolate from the filled level 1 (hier_fill.frag), continuous across borders.
    const int from = 1;
    ivec2 size = textureSize(uFilledBounded, from);
    vec2 u = (vec2(pixel) + 0.5) / float(1 << from) - 0.5;
    ivec2 i0 = ivec2(floor(u));
    vec2 f = u - vec2(i0);
    vec3 x = texelFetch(uPosition, pixel, 0).xyz, n = normalize(normal.xyz);
    float tolerance = uDepthTolerance * distance(x, uView.positionNear.xyz);
    float weight = 0.0;
    ivec2 parent = pixel >> from;
    for (int c = 0; c < 4; ++c) {
      ivec2 o = ivec2(c & 1, c >> 1);
      ivec2 q = i0 + o;
      if (any(lessThan(q, ivec2(0))) || any(greaterThanEqual(q, size))) continue;
      vec4 bq = texelFetch(uFilledBounded, q, from);
      if (bq.a < 0.5) continue;
      if (q != parent && (dot(n, texelFetch(uLevelNormal, q, from).xyz) < uCosNormalTolerance ||
                          abs(dot(n, texelFetch(uLevelPosition, q, from).xyz - x)) > tolerance)) continue;
      float w = (o.x == 1 ? f.x : 1.0 - f.x) * (o.y == 1 ? f.y : 1.0 - f.y);
      bounded += w * bq.rgb;
      residual += w * texelFetch(uFilledResidual, q, from).rgb;
      emitter += w * texelFetch(uFilledEmitter, q, from).rgb;
      weight += w;
    }
    if (weight > 0.0) {
      bounded /= weight;
      residual /= weight;
      emitter /= weight;
    } else {
      bounded = texelFetch(uFilledBounded, parent, from).rgb;
      residual = texelFetch(uFilledResidual, parent, from).rgb;
      emitter = texelFetch(uFilledEmitter, parent, from).rgb;
    }
  }
  vec3 albedo = texelFetch(uAlbedo, pixel, 0).rgb * ML_INV_PI;
  oIndirect = vec4(albedo * bounded, 1.0);
  oResidual = vec4(albedo * residual, 1.0);
  oEmitter = vec4(albedo * emitter, 1.0);
  oLevel = vec4(float(level), texelFetch(uResidual, own, level).a, 0.0, 1.0);
}
