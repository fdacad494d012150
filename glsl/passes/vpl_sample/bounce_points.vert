#version 450 core
// Imperfect reflective shadow map (vpl_sample.bounce_visibility = ism): the source VPL's paraboloid map drawn
// from its slice of the surface point set instead of the triangles [RGKSDK09]. Each point stands for an equal share
// A of the scene's area and receives Φ_j · cos θ_j / π · A · |cos θ_p| / d² from the source; it reflects ρ of that.
// Pass 0 keeps the nearest point per texel (depth only); pass 1 adds up, per texel, every point within a relative
// depth tolerance of that nearest one (additive blending), so co-visible points of one surface share a texel
// without losing flux.
#include "common/frame.glsl"
#include "common/math.glsl"
#include "common/paraboloid.glsl"
#include "common/vpls.glsl"
#include "passes/vpl_sample/source.glsl"
// vpl_light: the medium between the source and the point (marched; vpl_transmittance runs later).
#include "common/vpl_light.glsl"

struct BouncePoint {
  vec4 positionArea;  // xyz: world position (m), w: area it stands for (m²)
  vec4 normal;        // xyz: unit geometric normal
  vec4 albedo;        // rgb: its material's albedo
};
layout(std430, binding = ML_BINDING_BOUNCE_POINTS) readonly buffer BouncePoints { BouncePoint uPoints[]; };

uniform int uFirstPoint;     // the source's slice
uniform int uResolution;     // texels a side
uniform float uFar;          // m
uniform int uPass;           // 0: nearest depth, 1: accumulate
uniform float uDepthTolerance;  // pass 1: points up to this fraction behind the nearest still count

layout(location = 0) out vec3 vPosition;
layout(location = 1) out vec3 vNormal;
layout(location = 2) out vec3 vFlux;

// Points must lie this far above the source's surface (as a fraction of their distance): its own surface.
const float ML_HORIZON_SLOPE = 1e-3;

void main() {
  BouncePoint pt = uPoints[uFirstPoint + gl_VertexID];
  VplGpu vpl = uVpls[sourceVpl()];
  vec3 n = vpl.normal.xyz, t, b;
  orthonormalFrame(n, t, b);
  vec3 toPoint = pt.positionArea.xyz - vpl.positionBounce.xyz;
  vec3 local = toFrame(toPoint, t, b, n);
  float d2 = dot(local, local);
  float dist = sqrt(d2);
  gl_PointSize = 1.0;
  if (!(dist > 0.0) || local.z <= ML_HORIZON_SLOPE * dist) {
    gl_Position = vec4(2.0, 2.0, 2.0, 1.0);  // outside the clip volume
    return;
  }
  vec3 dir = local / dist;
  vec2 uv = paraboloidFromDirection(dir);
  // The texel centre, so the point never straddles two texels.
  vec2 texel = (floor((uv * 0.5 + 0.5) * float(uResolution)) + 0.5) / float(uResolution) * 2.0 - 1.0;
  float depth = clamp(dist / uFar, 0.0, 1.0);
  if (uPass == 1) depth *= 1.0 - uDepthTolerance;
  gl_Position = vec4(texel, depth * 2.0 - 1.0, 1.0);
  vec3 worldDir = toPoint / dist;
  float cosPoint = abs(dot(pt.normal.xyz, worldDir));
  // A point nearer than its own patch's radius would see a singular 1/d²: its patch subtends at most 2π·A/(π r²).
  float area = pt.positionArea.w;
  float solidAngle = min(area * cosPoint / d2, 2.0 * ML_PI);
  vNormal = dot(pt.normal.xyz, worldDir) > 0.0 ? -pt.normal.xyz : pt.normal.xyz;  // facing the source
  vPosition = pt.positionArea.xyz;
  vFlux = pt.albedo.rgb * vpl.flux.rgb *
          (sourceScale() * dir.z * ML_INV_PI * solidAngle * vplTransmittance(sourceVpl(), vpl, vPosition));
}
