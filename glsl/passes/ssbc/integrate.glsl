#pragma once
// One application of the residual operator at one receiver pixel (integrate.frag, and upsample.frag where no
// low-resolution receiver shares a pixel's surface): Σ over the patches of max(G − b, 0) L_{k−1}(y) dA_y, before
// ρ_x/π. brute: every pixel of the window; hierarchical: top-down over the pyramid (integrate.frag explains).
#include "common/math.glsl"
#include "passes/ssbc/ssbc.glsl"
#include "shared/Bindings.h"

layout(binding = ML_UNIT_GBUFFER_POSITION) uniform sampler2D uPosition;
layout(binding = ML_UNIT_GBUFFER_NORMAL) uniform sampler2D uNormal;
layout(binding = ML_UNIT_GBUFFER_ALBEDO) uniform sampler2D uAlbedo;
layout(binding = ML_UNIT_SOURCE) uniform sampler2D uViewDepth;
layout(binding = ML_UNIT_SSBC_AREA) uniform sampler2D uArea;
layout(binding = ML_UNIT_SSBC_NORMAL) uniform sampler2D uPatchNormal;
layout(binding = ML_UNIT_SSBC_SHAPE) uniform sampler2D uShape;
layout(binding = ML_UNIT_SSBC_RADIANCE) uniform sampler2D uRadiance;

uniform int uIntegrator;      // ML_SSBC_BRUTE or ML_SSBC_HIERARCHICAL
uniform float uBound;         // b (1/m²), > 0
uniform float uPixelSize;     // s: image-plane size of a pixel at unit distance
uniform float uNearPlane;     // m
uniform int uMaxRadius;       // pixels
uniform int uLevels;          // levels of the pyramids
uniform float uRefineRatio;   // a node is accepted when radius < this × (distance − radius)
uniform int uCull;            // ssbc.cull: skip a node whose geometry term cannot exceed b (residualNodeBound)
uniform ivec2 uSize;
// The first iteration's patches (shared/Ssbc.h): uPatchMode ML_SSBC_PATCHES_RECORD stores each receiver's patches
// at its slot, ML_SSBC_PATCHES_REPLAY sums them against the current radiance pyramid (bit-identical to traversing
// again: the same weights in the same order).
uniform int uPatchMode;
uniform uint uPatchPoolSize;  // entries in the pool
layout(std430, binding = ML_BINDING_SSBC_PATCH_INDEX) buffer SsbcPatchIndex { uvec2 uPatchIndex[]; };
layout(std430, binding = ML_BINDING_SSBC_PATCH_POOL) buffer SsbcPatchPool {
  uint uPatchCount;
  uint uPatchPad[3];
  uvec2 uPatches[];
};
uint gPatchBase = 0u, gPatchCount = 0u;
bool gPatchRecord = false;

// One patch: w = max(G − b, 0) of the node at (node, l), times its Σ dA·L; recorded when recording.
vec3 ssbcPatch(ivec2 node, int l, float w) {
  if (gPatchRecord) {
    if (gPatchCount < uint(ML_SSBC_PATCH_CAP))
      uPatches[gPatchBase + gPatchCount] =
          uvec2(uint(node.x) | (uint(node.y) << 14) | (uint(l) << 28), floatBitsToUint(w));
    ++gPatchCount;
  }
  return w * texelFetch(uRadiance, node, l).rgb;
}

int startLevel(int radius) {
  // The coarsest level whose nodes still split the window (2R + 1 pixels) into at most 4 per axis.
  int level = 0;
  while (level < uLevels - 1 && (2 * radius + 1) > 4 * (1 << level)) ++level;
  return level;
}

// Nodes the hierarchical traversal of the last ssbcIntegrate call visited (culled and refined ones included; brute:
// the window's pixels): the cost, where `samples` is the patches evaluated. Written to ssbc_samples A.
float gSsbcVisits = 0.0;

// The integral at a geometry pixel, before ρ_x/π; samples: patches evaluated; capped: 1 if the window was capped.
// slot: the receiver's place in the patch index (uPatchMode).
vec3 ssbcIntegrate(ivec2 pixel, uint slot, out float samples, out float capped) {
  gSsbcVisits = 0.0;
  gPatchRecord = false;
  if (uPatchMode == ML_SSBC_PATCHES_REPLAY) {
    uvec2 record = uPatchIndex[slot];
    if ((record.y & ML_SSBC_PATCH_VALID) != 0u) {
      uint n = record.y & ~ML_SSBC_PATCH_VALID;
      vec3 sum = vec3(0.0);
      for (uint i = 0u; i < n; ++i) {
        uvec2 e = uPatches[record.x + i];
        ivec2 node = ivec2(int(e.x & 0x3fffu), int((e.x >> 14) & 0x3fffu));
        sum += uintBitsToFloat(e.y) * texelFetch(uRadiance, node, int(e.x >> 28)).rgb;
      }
      samples = float(n);
      capped = 0.0;
      gSsbcVisits = float(n);
      return sum;
    }
  }
  if (uPatchMode == ML_SSBC_PATCHES_RECORD && uIntegrator == ML_SSBC_HIERARCHICAL) {
    gPatchBase = atomicAdd(uPatchCount, uint(ML_SSBC_PATCH_CAP));
    gPatchCount = 0u;
    gPatchRecord = gPatchBase + uint(ML_SSBC_PATCH_CAP) <= uPatchPoolSize;
  }
  vec4 position = texelFetch(uPosition, pixel, 0);
  vec3 gX = position.xyz;
  vec3 gN = texelFetch(uNormal, pixel, 0).xyz;
  float gBoundingRadius = inversesqrt(uBound);
  float depth = texelFetch(uViewDepth, pixel, 0).r;
  float nearest = depth - gBoundingRadius;
  float radiusPixels = nearest > uNearPlane ? gBoundingRadius / (nearest * uPixelSize) : 1e30;
  int radius = int(min(ceil(radiusPixels), float(uMaxRadius)));
  capped = radiusPixels > float(uMaxRadius) ? 1.0 : 0.0;

  vec3 sum = vec3(0.0);
  samples = 0.0;
  if (uIntegrator == ML_SSBC_BRUTE) {
    ivec2 lo = max(pixel - radius, ivec2(0)), hi = min(pixel + radius, uSize - 1);
    for (int y = lo.y; y <= hi.y; ++y) {
      for (int x = lo.x; x <= hi.x; ++x) {
        ivec2 q = ivec2(x, y);
        vec4 a = texelFetch(uArea, q, 0);
        gSsbcVisits += 1.0;
        if (a.w == 0.0 || q == pixel) continue;
        vec3 p = a.xyz / a.w;
        if (dot(p - gX, p - gX) >= gBoundingRadius * gBoundingRadius) continue;
        sum += residualGeometry(gX, gN, p, texelFetch(uNormal, q, 0).xyz, uBound) * texelFetch(uRadiance, q, 0).rgb;
        samples += 1.0;
      }
    }
  } else {
    // Depth-first over each start node's quadtree without a stack (llvmpipe keeps local arrays in memory): after
    // a node is taken or skipped, move to its next sibling, climbing while it was the last of four.
    int level = startLevel(radius);
    ivec2 lo = max(pixel - radius, ivec2(0)) >> level, hi = min(pixel + radius, uSize - 1) >> level;
    for (int sy = lo.y; sy <= hi.y; ++sy) {
      for (int sx = lo.x; sx <= hi.x; ++sx) {
        ivec2 node = ivec2(sx, sy);
        int l = level;
        while (true) {
          bool refine = false;
          vec4 a = texelFetch(uArea, node, l);
          gSsbcVisits += 1.0;
          if (a.w > 0.0 && !(l == 0 && node == pixel)) {
            vec3 c = a.xyz / a.w;
            vec4 nr = texelFetch(uPatchNormal, node, l);
            float r = nr.w;
            float dist = length(c - gX);
            // Else wholly outside the bounding sphere; with ssbc.cull also a node none of whose points can have
            // G > b from x (read before the shape: its spread bounds the normals).
            vec4 shape = l > 0 ? texelFetch(uShape, node, l) : vec4(0.0);
            if (dist - r < gBoundingRadius &&
                (l == 0 || uCull == 0 ||
                 !(residualNodeBound(gX, gN, c, r, normalize(nr.xyz), shape.w) <= uBound))) {
              bool take = l == 0 ? dist * dist < gBoundingRadius * gBoundingRadius : false;
              if (l > 0) {
                bool isSmooth = shape.z != 0.0;
                vec3 mean = normalize(nr.xyz);
                // The receiver's own flat surface (ML_SSBC_COPLANAR): most of every window, and it sends nothing.
                bool coplanar = isSmooth && shape.w + acos(clamp(dot(mean, gN), -1.0, 1.0)) <= ML_SSBC_COPLANAR &&
                                abs(dot(c - gX, gN)) <= sin(ML_SSBC_COPLANAR) * (dist + r);
                bool inside = dist + r < gBoundingRadius;
                take = !coplanar && isSmooth && inside && r < uRefineRatio * (dist - r);
                // A node that is not one smooth surface (a crease, an edge) but small from x at half the ratio is
                // taken as its four children, each with its own mean normal, instead of refining to pixels.
                bool asChildren = !coplanar && !isSmooth && inside && r < 0.5 * uRefineRatio * (dist - r);
                if (asChildren) {
                  for (int i = 0; i < 4; ++i) {
                    ivec2 child = node * 2 + ivec2(i & 1, i >> 1);
                    vec4 ca = texelFetch(uArea, child, l - 1);
                    if (ca.w == 0.0) continue;
                    vec4 cn = texelFetch(uPatchNormal, child, l - 1);
                    sum += ssbcPatch(child, l - 1, residualGeometry(gX, gN, ca.xyz / ca.w, normalize(cn.xyz), uBound));
                    samples += 1.0;
                  }
                }
                refine = !coplanar && !take && !asChildren;
              }
              if (take) {
                sum += ssbcPatch(node, l, residualGeometry(gX, gN, c, normalize(nr.xyz), uBound));
                samples += 1.0;
              }
            }
          }
          if (refine) {
            node *= 2;
            --l;
            continue;
          }
          // Next sibling, climbing out of finished quads; done when back at the start level.
          while (l < level && (node.x & 1) == 1 && (node.y & 1) == 1) {
            node >>= 1;
            ++l;
          }
          if (l == level) break;
          node = (node.x & 1) == 0 ? node + ivec2(1, 0) : ivec2(node.x - 1, node.y + 1);
        }
      }
    }
  }
  if (gPatchRecord)
    uPatchIndex[slot] = gPatchCount <= uint(ML_SSBC_PATCH_CAP) ? uvec2(gPatchBase, gPatchCount | ML_SSBC_PATCH_VALID)
                                                               : uvec2(0u);
  return sum;
}
