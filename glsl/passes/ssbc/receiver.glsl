#pragma once
// ssbc.scale s > 1: texel t of the low-resolution grid stands for the s×s pixel block from s·t; its receiver is
// the block's top-left pixel when that sees a surface (so receivers sit on a regular grid and interpolating them is
// bilinear), else the block's first geometry pixel in row order; (-1, -1) when the block sees none. Reads the
// G-buffer position (uPosition) and the image size (uSize) of integrate.glsl.
ivec2 ssbcReceiver(ivec2 t, int s) {
  ivec2 base = t * s;
  for (int j = 0; j < s; ++j) {
    for (int i = 0; i < s; ++i) {
      ivec2 p = base + ivec2(i, j);
      if (all(lessThan(p, uSize)) && texelFetch(uPosition, p, 0).w != 0.0) return p;
    }
  }
  return ivec2(-1);
}
