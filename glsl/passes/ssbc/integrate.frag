#version 450 core
// One SSBC iteration: L_k(x) = ρ_x/π · ∫ max(G(x, y) − b, 0) L_{k−1}(y) dA_y over the visible surfaces within
// the bounding radius r_b = 1/√b of x, read from the pyramids (engine/README.md, Formulas).
//   brute:        every pixel of the window that covers the bounding sphere on screen (the reference);
//   hierarchical: top-down over the pyramid: a node that is one smooth surface, small as seen from x (radius /
//                 distance below uRefineRatio) and wholly inside the bounding sphere is taken as one patch
//                 (centroid, mean normal, Σ dA, Σ dA·L); a node wholly outside is skipped; others refine.
// The window is the conservative projection of the bounding sphere (radius r_b at view depth z − r_b), capped at
// uMaxRadius pixels: beyond the cap nothing is integrated and the heat map marks the pixel.
// With ssbc.scale s > 1 it runs on the low-resolution grid: texel t integrates at the receiver pixel
// ssbcReceiver(t, s) (the block's top-left pixel, or its first geometry pixel) and writes the integral before the
// albedo (times 1/π); upsample.frag interpolates it to the pixels on the same surface and applies their albedo.
#include "passes/ssbc/integrate.glsl"
#include "passes/ssbc/receiver.glsl"

layout(location = 0) out vec4 oRadiance;  // rgb: L_k (W m⁻² sr⁻¹)
layout(location = 1) out vec4 oStats;     // x: patches evaluated, y: 1 if the window was capped

uniform int uScale;  // ssbc.scale
uniform uint uSlotBase;   // the patch index slot of texel (0, 0); a row holds uSlotWidth
uniform uint uSlotWidth;

void main() {
  ivec2 t = ivec2(gl_FragCoord.xy);
  oRadiance = vec4(0.0, 0.0, 0.0, 1.0);
  oStats = vec4(0.0);
  ivec2 pixel = uScale == 1 ? t : ssbcReceiver(t, uScale);
  if (pixel.x < 0 || texelFetch(uPosition, pixel, 0).w == 0.0) return;  // background neither gives nor receives
  float samples, capped;
  vec3 sum = ssbcIntegrate(pixel, uSlotBase + uint(t.y) * uSlotWidth + uint(t.x), samples, capped);
  vec3 albedo = uScale == 1 ? texelFetch(uAlbedo, pixel, 0).rgb : vec3(1.0);
  oRadiance = vec4(albedo * ML_INV_PI * sum, 1.0);
  oStats = vec4(samples, capped, 0.0, gSsbcVisits);
}
