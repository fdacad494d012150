#pragma once
// The faces of a VPL's exact shadow map (shadow_exact): a hemicube in the VPL's frame (z = normal), face 0
// looking along +z and faces 1-4 along +x, −x, +y, −y, each a 90° perspective view stored as one square tile of
// the atlas; the tile of (VPL i, face f) is i * ML_VPL_SHADOW_FACES + f, row-major over uAtlasColumns columns.
// Texels hold the linear distance from the VPL divided by the far distance.
#include "shared/Vpl.h"

// Face coordinates (a, b, c) of a direction in the VPL's frame: c is along the face's axis, (a, b) across it.
vec3 hemicubeFaceCoordinates(int face, vec3 d) {
  if (face == 0) return vec3(d.x, d.y, d.z);
  if (face == 1) return vec3(d.y, d.z, d.x);
  if (face == 2) return vec3(d.y, d.z, -d.x);
  if (face == 3) return vec3(d.x, d.z, d.y);
  return vec3(d.x, d.z, -d.y);
}

// The face a direction with d.z >= 0 falls on.
int hemicubeFace(vec3 d) {
  vec3 a = abs(d);
  if (d.z >= a.x && d.z >= a.y) return 0;
  if (a.x >= a.y) return d.x > 0.0 ? 1 : 2;
  return d.y > 0.0 ? 3 : 4;
}

ivec2 shadowTileOrigin(int tile, int columns, int resolution) {
  return ivec2(tile % columns, tile / columns) * resolution;
}
