#pragma once
// Media VPLs by random walks from the spot lights on the CPU (../shared/DESIGN.md §3 "Media VPLs"): free flight by
// delta tracking in scene.media[0] against brick majorants, surfaces by Embree ray casting, a VPL at every
// vertex (Henyey–Greenstein scattering in the medium, cosine-weighted diffuse bounces on surfaces, no Russian
// roulette). Embree stays inside MediaWalk.cpp.
//
// What is read when: the triangles, the materials' albedo and medium 0's density grid are copied at construction
// (build a new walker when they change); the lights and medium 0's sigmaTScale, albedo and g are read from the
// scene at every walk() (so a moving light needs no rebuild). The scene must outlive the walker.
#include <cstdint>
#include <memory>
#include <vector>

#include <glm/glm.hpp>

#include "scene/Scene.h"

namespace ml {

struct WalkVpl {
  glm::vec3 position{0.0f};
  glm::vec3 axis{0.0f};   // medium vertex: unit propagation direction of the path arriving there (it emits Φ p(θ), θ from this axis);
                          // surface vertex: unit geometric normal on the side the path arrived from
  glm::vec3 flux{0.0f};   // W, RGB: the path's flux after this vertex's albedo (Φ·albedo at a medium vertex, Φ·ρ at a surface)
  int order = 1;          // vertex index along the path: 1 = first vertex after the light
  bool medium = false;
};

struct MediaWalkOptions {
  int maxVpls = 1024;     // record at most this many VPLs (see "walk count" below)
  int depth = 8;          // most vertices per path (the walk's truncation)
  uint32_t seed = 1;
  bool skipSurfacePrefix = true;  // do not record a vertex while every vertex of its path so far (itself included) is on a surface
  int walks = 0;          // > 0: exactly this many walks, recording everything that fits (tests); 0: as many as fit maxVpls
};

struct MediaWalkResult {
  std::vector<WalkVpl> vpls;
  int walks = 0;                          // paths the flux is normalised by
  std::vector<glm::dvec3> fluxByOrder;    // sum of the *recorded* VPLs' flux by order (index order − 1), size depth
  std::vector<glm::dvec3> allFluxByOrder; // the same over every vertex, recorded or not (tests)
  double seconds = 0.0;                   // wall time of walk()
};

class MediaWalker {
 public:
  explicit MediaWalker(const Scene& scene);  // builds the Embree scene from the scene's triangles; uses scene.media[0] if any
  ~MediaWalker();
  MediaWalker(const MediaWalker&) = delete;
  MediaWalker& operator=(const MediaWalker&) = delete;
  MediaWalkResult walk(const MediaWalkOptions& options) const;
  // One ray cast (tests): distance to the first surface along o + t d, t in (tMin, tMax), or +inf.
  float intersect(glm::vec3 o, glm::vec3 d, float tMin, float tMax) const;

 private:
  struct Impl;
  std::unique_ptr<Impl> mImpl;
};

// Henyey–Greenstein sampling (the inverse of the CDF of p(θ), media::hgPhase): cos θ between the old and the new
// propagation direction for u in [0, 1). |g| ≥ 1 − 1e-6 gives the limit (cos θ = ±1), |g| < 1e-3 the isotropic
// phase; g is clamped to [−1, 1].
double sampleHgCosTheta(double g, double u);
// A unit direction scattered from the unit direction `dir`: cos θ from u1 (sampleHgCosTheta), azimuth 2π u2.
glm::vec3 sampleHgDirection(const glm::vec3& dir, double g, double u1, double u2);

}  // namespace ml
