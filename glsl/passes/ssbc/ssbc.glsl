#pragma once
// Shared pieces of the ssbc shaders (engine/README.md, Formulas; "Bias compensation"):
//   (T_r L)(x) = ∫ ρ_x/π · max(G(x, y) − b, 0) · L(y → x) dA_y over the G-buffer within the bounding radius
//   1/√b of x, visibility assumed, with a pixel y at camera distance t_y standing for dA_y = Ω_pixel t_y² /
//   |cos θ_cam,y|.
#include "shared/Ssbc.h"

// |cos θ_cam| below this is taken as this: a pixel seeing a surface edge-on stands for a bounded area.
const float ML_SSBC_MIN_COS_CAMERA = 0.05;
// A node whose normals all lie within this angle of the receiver's normal, and whose points lie within this
// angle of the receiver's tangent plane, is the receiver's own flat surface: cos θ_x ≈ 0 for all of it, so it
// sends nothing and is skipped whole (rad; 1°). Curved surfaces (the integrating sphere) are not flat at this
// tolerance beyond their nearest pixels, whose share is negligible.
const float ML_SSBC_COPLANAR = 0.017453;
// Pairs nearer than √this are the same point (m²): no transport between them.
const float ML_SSBC_MIN_DISTANCE2 = 1e-10;

// The residual geometry term max(G − b, 0) between a receiver (x, nx) and a patch (y, ny).
float residualGeometry(vec3 x, vec3 nx, vec3 y, vec3 ny, float bound) {
  vec3 d = y - x;
  float d2 = dot(d, d);
  if (!(d2 > ML_SSBC_MIN_DISTANCE2)) return 0.0;
  vec3 w = d * inversesqrt(d2);
  float g = max(dot(nx, w), 0.0) * max(-dot(ny, w), 0.0) / d2;
  return max(g - bound, 0.0);
}

// An upper bound of the geometry term cos θ_x cos θ_y / d² between a receiver (x, unit nx) and every point of a
// pyramid node: points within the sphere (c, r), their normals within `spread` (rad) of the unit `mean`. With
// β = asin(r / |c − x|) the largest angle between the direction w to c and the direction to a point of the sphere:
// θ_x >= angle(nx, w) − β, θ_y >= angle(mean, −w) − spread − β, d >= |c − x| − r; the cosines of those differences
// by the angle-difference identities (no inverse trigonometry), each raised by ML_SSBC_CULL_MARGIN against
// rounding. When the bound is <= b, max(G − b, 0) is zero for every patch the node's subtree would evaluate (their
// centroids lie in the sphere and their mean normals in the cone), so the node is skipped whole (ssbc.cull; exact).
// Huge when x lies in the sphere or the mean normal is undefined (a NaN is never read as a bound). CPU twin:
// engine/passes/ssbc/SsbcMath.h.
const float ML_SSBC_CULL_MARGIN = 1e-3;
float residualNodeBound(vec3 x, vec3 nx, vec3 c, float r, vec3 mean, float spread) {
  vec3 d = c - x;
  float dist = length(d);
  if (!(dist > r * 1.001 + 1e-6) || !(dot(mean, mean) > 0.5) || !(spread >= 0.0)) return 1e30;  // no bound
  vec3 w = d / dist;
  float sb = r / dist, cb = sqrt(max(1.0 - sb * sb, 0.0));
  // cos θ_x <= cos(max(α − β, 0)), cos α = nx · w: 1 when α <= β.
  float ca = dot(nx, w), sa = sqrt(max(1.0 - ca * ca, 0.0));
  float cx = ca >= cb ? 1.0 : ca * cb + sa * sb;
  // cos θ_y <= cos(max(α' − γ, 0)), cos α' = −mean · w, γ = β + spread: 1 when α' <= γ (always when γ >= π).
  float cs = cos(spread), ss = sin(spread);
  float cg = cb * cs - sb * ss, sg = sb * cs + cb * ss;
  float cay = -dot(mean, w), say = sqrt(max(1.0 - cay * cay, 0.0));
  float cy = (sg < 0.0 || spread >= 3.1415926 || cay >= cg) ? 1.0 : cay * cg + say * sg;
  cx = min(max(cx, 0.0) + ML_SSBC_CULL_MARGIN, 1.0);
  cy = min(max(cy, 0.0) + ML_SSBC_CULL_MARGIN, 1.0);
  float near = dist - r;
  return 1.001 * cx * cy / (near * near);
}
