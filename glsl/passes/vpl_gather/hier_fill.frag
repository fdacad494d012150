#version 450 core
// Hierarchical shading's cascaded upsampling, levels top..1 from the top down (after every level is shaded): every
// smooth texel of level l gets a value, its own where level l shaded it, else the bilinear interpolation of the
// filled level l+1 over the four nearest texels on its surface (as hier_upsample.frag does for a pixel). Pixels
// then interpolate from the filled level 1 wherever their level is >= 1, so the light is continuous across the
// border between regions that stopped at different levels (interpolating each pixel from its own level left a
// seam there, the difference of two interpolations, that FLIP sees as block edges).
#include "common/view.glsl"
#include "passes/vpl_gather/hierarchy.glsl"

layout(binding = ML_UNIT_GATHER_LEVEL_POSITION) uniform sampler2D uLevelPosition;
layout(binding = ML_UNIT_GATHER_LEVEL_NORMAL) uniform sampler2D uLevelNormal;
layout(binding = ML_UNIT_GATHER_SMOOTH) uniform sampler2D uSmooth;
layout(binding = ML_UNIT_GATHER_BOUNDED) uniform sampler2D uBounded;    // the level's own shading (a: shaded)
layout(binding = ML_UNIT_GATHER_RESIDUAL) uniform sampler2D uResidual;
layout(binding = ML_UNIT_GATHER_EMITTER) uniform sampler2D uEmitter;
// The filled level l+1, bound with that level as its only one (lod 0), since level l of the same pyramid is being
// drawn; a: has a value. (TILE_MIN: a unit the tile culling uses only in its own pass.)
layout(binding = ML_UNIT_SOURCE) uniform sampler2D uFilledBounded;
layout(binding = ML_UNIT_SOURCE_2) uniform sampler2D uFilledResidual;
layout(binding = ML_UNIT_GATHER_TILE_MIN) uniform sampler2D uFilledEmitter;
uniform int uLevel;
uniform int uTop;
uniform float uCosNormalTolerance;
uniform float uDepthTolerance;  // fraction of the view distance

layout(location = 0) out vec4 oBounded;
layout(location = 1) out vec4 oResidual;
layout(location = 2) out vec4 oEmitter;

void main() {
  ivec2 t = ivec2(gl_FragCoord.xy);
  oBounded = vec4(0.0);
  oResidual = vec4(0.0);
  oEmitter = vec4(0.0);
  vec4 own = texelFetch(uBounded, t, uLevel);
  if (own.a > 0.5) {
    oBounded = own;
    oResidual = texelFetch(uResidual, t, uLevel);
    oEmitter = texelFetch(uEmitter, t, uLevel);
    return;
  }
  if (uLevel >= uTop || texelFetch(uSmooth, t, uLevel).r < 0.5) return;
  vec4 position = texelFetch(uLevelPosition, t, uLevel);
  if (position.w == 0.0) return;
  int parent = uLevel + 1;
  ivec2 size = textureSize(uFilledBounded, 0);
  vec2 u = (vec2(t) + 0.5) * 0.5 - 0.5;
  ivec2 i0 = ivec2(floor(u));
  vec2 f = u - vec2(i0);
  vec3 x = position.xyz;
  vec3 n = normalize(texelFetch(uLevelNormal, t, uLevel).xyz);
  float tolerance = uDepthTolerance * distance(x, uView.positionNear.xyz);
  vec3 bounded = vec3(0.0), residual = vec3(0.0), emitter = vec3(0.0);
  float weight = 0.0;
  for (int c = 0; c < 4; ++c) {
    ivec2 o = ivec2(c & 1, c >> 1);
    ivec2 q = i0 + o;
    if (any(lessThan(q, ivec2(0))) || any(greaterThanEqual(q, size))) continue;
    vec4 bq = texelFetch(uFilledBounded, q, 0);
    if (bq.a < 0.5) continue;
    if (q != (t >> 1) && (dot(n, texelFetch(uLevelNormal, q, parent).xyz) < uCosNormalTolerance ||
                          abs(dot(n, texelFetch(uLevelPosition, q, parent).xyz - x)) > tolerance)) continue;
    float w = (o.x == 1 ? f.x : 1.0 - f.x) * (o.y == 1 ? f.y : 1.0 - f.y);
    bounded += w * bq.rgb;
    residual += w * texelFetch(uFilledResidual, q, 0).rgb;
    emitter += w * texelFetch(uFilledEmitter, q, 0).rgb;
    weight += w;
  }
  if (weight <= 0.0) return;
  oBounded = vec4(bounded / weight, 1.0);
  oResidual = vec4(residual / weight, texelFetch(uFilledResidual, t >> 1, 0).a);
  oEmitter = vec4(emitter / weight, 1.0);
}
