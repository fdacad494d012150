#pragma once
// CPU twins of the media shaders (engine/README.md, Formulas; glsl/common/media.glsl, glsl/passes/avsm,
// glsl/passes/media_single): the Henyey–Greenstein phase function, the grid's box-filter downsampling and brick
// majorants, trilinear lookups as a 3D texture does them, transmittance by marching, and AVSM node compression.
// Used by media_grid (downsampling, majorants) and by the tests as references.
#include <algorithm>
#include <cmath>
#include <vector>

#include <glm/glm.hpp>

#include "scene/Scene.h"

namespace ml::media {

constexpr double kPi = 3.14159265358979323846;

// p(θ) = (1 − g²) / (4π (1 + g² − 2g cos θ)^{3/2}), θ between the propagation directions.
inline double hgPhase(double cosTheta, double g) {
  const double d = 1.0 + g * g - 2.0 * g * cosTheta;
  return (1.0 - g * g) / (4.0 * kPi * d * std::sqrt(std::max(d, 1e-300)));
}

// A dense grid of `size` texels averaged over factor³ blocks (zeros beyond the edge), factor = the smallest integer
// that brings every axis to at most maxResolution. The texture spans size·factor source texels, so the world
// transform stays that of the source (DensityGrid::worldToUvw with size · factor).
struct Downsampled {
  glm::ivec3 size{0};
  int factor = 1;
  std::vector<float> values;
};
inline Downsampled downsample(const DensityGrid& g, int maxResolution) {
  Downsampled out;
  const int longest = std::max({g.size.x, g.size.y, g.size.z});
  out.factor = std::max(1, (longest + maxResolution - 1) / maxResolution);
  const int f = out.factor;
  out.size = (g.size + glm::ivec3(f - 1)) / f;
  out.values.assign(size_t(out.size.x) * out.size.y * out.size.z, 0.0f);
  if (f == 1) {
    out.values = g.values;
    return out;
  }
  const double inv = 1.0 / double(f * f * f);
  for (int k = 0; k < out.size.z; ++k)
    for (int j = 0; j < out.size.y; ++j)
      for (int i = 0; i < out.size.x; ++i) {
        double sum = 0.0;
        for (int c = 0; c < f; ++c)
          for (int b = 0; b < f; ++b)
            for (int a = 0; a < f; ++a) {
              const int x = i * f + a, y = j * f + b, z = k * f + c;
              if (x < g.size.x && y < g.size.y && z < g.size.z) sum += g.at(x, y, z);
            }
        out.values[(size_t(k) * out.size.y + j) * out.size.x + i] = float(sum * inv);
      }
  return out;
}

// Max over each brick of `brick`³ texels and the one-texel apron around it (what trilinear lookups inside the
// brick can read).
inline std::vector<float> brickMajorants(const std::vector<float>& values, glm::ivec3 size, int brick,
                                         glm::ivec3* bricksOut) {
  const glm::ivec3 bricks = (size + glm::ivec3(brick - 1)) / brick;
  std::vector<float> out(size_t(bricks.x) * bricks.y * bricks.z, 0.0f);
  for (int k = 0; k < bricks.z; ++k)
    for (int j = 0; j < bricks.y; ++j)
      for (int i = 0; i < bricks.x; ++i) {
        float m = 0.0f;
        for (int z = std::max(0, k * brick - 1); z < std::min(size.z, (k + 1) * brick + 1); ++z)
          for (int y = std::max(0, j * brick - 1); y < std::min(size.y, (j + 1) * brick + 1); ++y)
            for (int x = std::max(0, i * brick - 1); x < std::min(size.x, (i + 1) * brick + 1); ++x)
              m = std::max(m, values[(size_t(z) * size.y + y) * size.x + x]);
        out[(size_t(k) * bricks.y + j) * bricks.x + i] = m;
      }
  *bricksOut = bricks;
  return out;
}

// Trilinear lookup at texture coordinates uvw (texel centres at (i + 0.5) / size, clamped to the edge), as GL.
inline double trilinear(const std::vector<float>& v, glm::ivec3 size, glm::dvec3 uvw) {
  const glm::dvec3 p = uvw * glm::dvec3(size) - 0.5;
  const glm::dvec3 base = glm::floor(p);
  const glm::dvec3 f = p - base;
  double sum = 0.0;
  for (int c = 0; c < 8; ++c) {
    const glm::ivec3 o((c & 1) ? 1 : 0, (c & 2) ? 1 : 0, (c & 4) ? 1 : 0);
    const glm::ivec3 q = glm::clamp(glm::ivec3(base) + o, glm::ivec3(0), size - 1);
    const double w = ((c & 1) ? f.x : 1 - f.x) * ((c & 2) ? f.y : 1 - f.y) * ((c & 4) ? f.z : 1 - f.z);
    sum += w * v[(size_t(q.z) * size.y + q.y) * size.x + q.x];
  }
  return sum;
}

// σ_t at a world point: sigmaTScale · density (0 outside the grid's box).
inline double sigmaT(const Medium& m, glm::dvec3 world) {
  const glm::dvec3 uvw = glm::dvec3(glm::dmat4(m.grid.worldToUvw()) * glm::dvec4(world, 1.0));
  if (glm::any(glm::lessThan(uvw, glm::dvec3(0.0))) || glm::any(glm::greaterThan(uvw, glm::dvec3(1.0)))) return 0.0;
  return double(m.sigmaTScale) * trilinear(m.grid.values, m.grid.size, uvw);
}

// exp(−∫ σ_t) from a to b by the midpoint rule with `steps` steps.
inline double transmittance(const Medium& m, glm::dvec3 a, glm::dvec3 b, int steps) {
  double tau = 0.0;
  const glm::dvec3 d = (b - a) / double(steps);
  for (int i = 0; i < steps; ++i) tau += sigmaT(m, a + (double(i) + 0.5) * d);
  return std::exp(-tau * glm::length(d));
}

// AVSM compression of a transmittance curve given as (depth, T) samples in order (glsl/passes/avsm/avsm.frag).
// Samples become candidate nodes only where the curve bends: a sample is skipped while the straight line from the
// last node to the newest sample passes within `epsilon` of every skipped one (a streaming line simplification,
// the "swinging door"); candidates are appended and, while there are more than `nodes`, the interior node whose
// removal changes the area under the piecewise-linear curve least is removed. Without the first step the
// least-area rule, fed every closely spaced sample, spends its nodes on the front of the curve (errors of 3e-3 to
// 5e-3 at 16 nodes on a box and two slabs, against 7e-4 and 9e-4 with it).
struct Node {
  double depth, t;
};
constexpr double kAvsmSimplifyEpsilon = 3e-5;  // ML_AVSM_SIMPLIFY_EPSILON
inline std::vector<Node> avsmCompress(const std::vector<Node>& samples, int nodes,
                                      double epsilon = kAvsmSimplifyEpsilon) {
  std::vector<Node> candidates;
  if (!samples.empty()) candidates.push_back(samples.front());
  double lo = -1e300, hi = 1e300;  // slopes from the last candidate that keep every skipped sample within epsilon
  bool skipping = false;
  for (size_t i = 1; i < samples.size(); ++i) {
    const Node& a = candidates.back();
    const Node& s = samples[i];
    const double dd = s.depth - a.depth;
    const double slope = dd > 0.0 ? (s.t - a.t) / dd : 0.0;
    if (skipping && (slope < lo || slope > hi)) {
      candidates.push_back(samples[i - 1]);  // the last sample the line could reach
      const Node& b = candidates.back();
      const double db = s.depth - b.depth;
      lo = db > 0.0 ? (s.t - epsilon - b.t) / db : -1e300;
      hi = db > 0.0 ? (s.t + epsilon - b.t) / db : 1e300;
      skipping = true;
      continue;
    }
    if (dd > 0.0) {
      lo = std::max(lo, (s.t - epsilon - a.t) / dd);
      hi = std::min(hi, (s.t + epsilon - a.t) / dd);
    }
    skipping = true;
  }
  if (samples.size() > 1 && (candidates.back().depth != samples.back().depth)) candidates.push_back(samples.back());
  std::vector<Node> out;
  for (const Node& s : candidates) {
    out.push_back(s);
    if (int(out.size()) <= nodes) continue;
    size_t worst = 1;
    double least = 1e300;
    for (size_t k = 1; k + 1 < out.size(); ++k) {
      const double area = std::abs((out[k].depth - out[k - 1].depth) * (out[k + 1].t - out[k - 1].t) -
                                   (out[k + 1].depth - out[k - 1].depth) * (out[k].t - out[k - 1].t));
      if (area < least) {
        least = area;
        worst = k;
      }
    }
    out.erase(out.begin() + std::ptrdiff_t(worst));
  }
  return out;
}
// T at depth from nodes: 1 before the first, linear between, the last value beyond.
inline double avsmLookup(const std::vector<Node>& nodes, double depth) {
  if (nodes.empty() || depth <= nodes.front().depth) return 1.0;
  for (size_t k = 1; k < nodes.size(); ++k)
    if (depth <= nodes[k].depth) {
      const double f = (depth - nodes[k - 1].depth) / std::max(nodes[k].depth - nodes[k - 1].depth, 1e-300);
      return nodes[k - 1].t + f * (nodes[k].t - nodes[k - 1].t);
    }
  return nodes.back().t;
}

// Approximate bias compensation's new vertex (glsl/passes/media_compensation/compensate.frag newVertex): the
// distance t on [0, r] from the truncated exponential of a locally homogeneous medium σ̄,
// pdf(t) = σ̄ e^{−σ̄ t} / (1 − e^{−σ̄ r}) (uniform 1/r when σ̄ r < 1e-4), for u in [0, 1); and 1 / pdf(t).
struct CompensationDistance {
  double t = 0.0, invPdf = 0.0;
};
inline CompensationDistance compensationDistance(double sigmaBar, double r, double u) {
  CompensationDistance d;
  if (sigmaBar * r > 1e-4) {
    const double mass = -std::expm1(-sigmaBar * r);
    d.t = std::min(-std::log(std::max(1.0 - u * mass, 1e-300)) / sigmaBar, r);
    d.invPdf = mass / (sigmaBar * std::exp(-sigmaBar * d.t));
  } else {
    d.t = u * r;
    d.invPdf = r;
  }
  return d;
}
// media_compensation.transmittance = march (compensate.frag newVertex): the medium along [0, r] as equal segments
// of constant σ_t; t drawn with pdf σ_t(t) τ(t) / (1 − τ(r)) by inverting the optical depth; returns t and
// mass = 1 − τ(r), so that τ σ_t / pdf = mass (the weight is α · mass · (1 − b t²)).
struct SegmentDistance {
  double t = 0.0, mass = 0.0;
};
inline SegmentDistance compensationSegmentDistance(const std::vector<double>& sigma, double r, double u) {
  SegmentDistance d;
  const double h = r / double(sigma.size());
  double total = 0.0;
  for (double s : sigma) total += s * h;
  if (!(total > 0.0)) return d;
  d.mass = -std::expm1(-total);
  const double target = total > 1e-4 ? -std::log(std::max(1.0 - u * d.mass, 1e-300)) : u * total;
  double before = 0.0;
  d.t = r;
  for (size_t k = 0; k < sigma.size(); ++k) {
    const double od = sigma[k] * h;
    if (target <= before + od && od > 0.0) {
      d.t = (double(k) + std::clamp((target - before) / od, 0.0, 1.0)) * h;
      break;
    }
    before += od;
  }
  return d;
}

// ∫_0^r σ_s e^{−σ_t t} max(1 − b t², 0) dt with r ≤ 1/√b (b = 0: no bound): what one compensation step restores
// in a homogeneous medium, per unit in-scattered radiance (the closed form the estimator is tested against).
inline double compensationClosedForm(double sigmaS, double sigmaT, double b, double r) {
  const double e = std::exp(-sigmaT * r);
  const double i0 = -std::expm1(-sigmaT * r) / sigmaT;
  const double s3 = sigmaT * sigmaT * sigmaT;
  const double i2 = 2.0 / s3 - e * (r * r / sigmaT + 2.0 * r / (sigmaT * sigmaT) + 2.0 / s3);
  return sigmaS * (i0 - b * i2);
}

}  // namespace ml::media
