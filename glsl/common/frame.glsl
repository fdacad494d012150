#pragma once
// Orthonormal frame around a unit vector n without a fixed "up" vector (Duff et al. 2017, "Building an
// Orthonormal Basis, Revisited"): continuous except at n.z = 0 sign flip, never degenerate. The CPU twin is
// orthonormalFrame() in engine/passes/common/ManyLightMath.h.
void orthonormalFrame(vec3 n, out vec3 t, out vec3 b) {
  float s = n.z >= 0.0 ? 1.0 : -1.0;
  float a = -1.0 / (s + n.z);
  float c = n.x * n.y * a;
  t = vec3(1.0 + s * n.x * n.x * a, s * c, -s * n.x);
  b = vec3(c, s + n.y * n.y * a, -n.y);
}

// World direction -> the frame's coordinates (z along n).
vec3 toFrame(vec3 v, vec3 t, vec3 b, vec3 n) { return vec3(dot(v, t), dot(v, b), dot(v, n)); }
