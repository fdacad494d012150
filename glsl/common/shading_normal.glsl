#pragma once
// An RSM texel on a surface with interpolated (shading) normals: the VPL it becomes is the surface patch itself, so
// it takes the patch's geometric normal (its cosine lobe and its shadow map's hemisphere stay on the patch's side of
// its plane); and a Lambertian BSDF evaluated on the shading normal (as a path tracer does, e.g. Mitsuba) reflects
// ρ · cos θ_s / cos θ_g of the flux that reaches the patch, θ_s and θ_g the incoming direction's angles to the shading
// and the geometric normal. For flat shading the ratio is 1.

// Most a texel's reflected flux is scaled by (a patch seen at grazing incidence under a steeper shading normal).
const float ML_MAX_SHADING_COSINE_RATIO = 16.0;

// Geometric normal: `plane` (the triangle's plane normal, any length; zero when unknown) facing `toSource`, else the
// shading normal `s` (unit, facing the source).
vec3 facingGeometricNormal(vec3 plane, vec3 s, vec3 toSource) {
  if (!(dot(plane, plane) > 1e-30)) return s;
  vec3 g = normalize(plane);
  return dot(g, toSource) < 0.0 ? -g : g;
}

// cos θ_s / cos θ_g for light arriving from unit direction `toSource` (g and s facing it), clamped to
// [0, ML_MAX_SHADING_COSINE_RATIO]; 1 when the geometric cosine vanishes.
float shadingCosineRatio(vec3 g, vec3 s, vec3 toSource) {
  float cg = dot(g, toSource);
  return cg > 0.0 ? clamp(dot(s, toSource) / cg, 0.0, ML_MAX_SHADING_COSINE_RATIO) : 1.0;
}
