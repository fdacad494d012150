#pragma once
// The compact targets of work lists (vpl_gather's hierarchy levels, ssbc's pixels integrated at themselves): entry
// i of a list is shaded by one fragment of a target `width` texels wide. Entries appended together are neighbouring
// texels (one SIMD group of the pass that appended them), so entries 16j .. 16j + 15 fill the 4×4 fragment block j
// (blocks in rows of width / 4), in the shape the rasteriser shades together: one culling tile, nearby shadow-map
// texels, the same branches. Row by row, a 4×4 block would mix four stretches of the list from far apart in the
// image. width: a multiple of ML_COMPACT_BLOCK (shared/Bindings.h).
#include "shared/Bindings.h"

uint compactIndex(ivec2 fragment, int width) {
  uint block = uint(fragment.y / ML_COMPACT_BLOCK) * uint(width / ML_COMPACT_BLOCK) + uint(fragment.x / ML_COMPACT_BLOCK);
  return block * uint(ML_COMPACT_BLOCK * ML_COMPACT_BLOCK) +
         uint((fragment.y % ML_COMPACT_BLOCK) * ML_COMPACT_BLOCK + fragment.x % ML_COMPACT_BLOCK);
}

ivec2 compactPlace(uint index, int width) {
  uint perRow = uint(width / ML_COMPACT_BLOCK), block = index / uint(ML_COMPACT_BLOCK * ML_COMPACT_BLOCK);
  uint within = index % uint(ML_COMPACT_BLOCK * ML_COMPACT_BLOCK);
  return ivec2(int((block % perRow) * uint(ML_COMPACT_BLOCK) + within % uint(ML_COMPACT_BLOCK)),
               int((block / perRow) * uint(ML_COMPACT_BLOCK) + within / uint(ML_COMPACT_BLOCK)));
}
