#pragma once
// The 2×2 percentage-closer lookup of the VPL shadow maps (exact hemicubes and imperfect paraboloids): the share
// of the four texels around `texel` (continuous texel coordinates of a square tile of `size` texels at `origin`
// of `atlas`, texel centres at i + 0.5 already subtracted) whose stored distance (texel · far) is at least `dq`,
// with bilinear weights.
float pcf2x2(sampler2D atlas, ivec2 origin, vec2 texel, int size, float far, float dq) {
  vec2 base = floor(texel);
  vec2 w = texel - base;
  float lit = 0.0;
  for (int j = 0; j < 4; ++j) {
    ivec2 o = ivec2(j & 1, j >> 1);
    ivec2 tc = clamp(ivec2(base) + o, ivec2(0), ivec2(size - 1));
    float stored = texelFetch(atlas, origin + tc, 0).r * far;
    float weight = (o.x == 1 ? w.x : 1.0 - w.x) * (o.y == 1 ? w.y : 1.0 - w.y);
    lit += dq <= stored ? weight : 0.0;
  }
  return lit;
}
