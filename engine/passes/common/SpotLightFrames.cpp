#include "passes/common/SpotLightFrames.h"

#include <algorithm>
#include <cmath>

#include <glm/gtc/matrix_transform.hpp>

namespace ml {

SpotShadowFrame spotShadowFrame(const SpotLight& light, const Aabb& bounds) {
  SpotShadowFrame f;
  const glm::vec3 dir = glm::normalize(light.direction);
  // The world axis least aligned with the light's axis: never degenerate.
  const glm::vec3 a = glm::abs(dir);
  const glm::vec3 up = (a.x <= a.y && a.x <= a.z) ? glm::vec3(1, 0, 0)
                       : (a.y <= a.z)             ? glm::vec3(0, 1, 0)
                                                  : glm::vec3(0, 0, 1);
  f.view = glm::lookAt(light.position, light.position + dir, up);
  float farthest = 1.0f;
  if (!bounds.empty()) {
    for (int i = 0; i < 8; ++i) {
      const glm::vec3 corner((i & 1) ? bounds.hi.x : bounds.lo.x, (i & 2) ? bounds.hi.y : bounds.lo.y,
                             (i & 4) ? bounds.hi.z : bounds.lo.z);
      farthest = std::max(farthest, glm::length(corner - light.position));
    }
  }
  f.farPlane = farthest * 1.01f;
  f.nearPlane = std::max(kSpotShadowMinNear, f.farPlane * kSpotShadowNearFraction);
  f.fovRad = 2.0f * std::min(float(ML_SPOT_SHADOW_MAX_HALF_FOV), glm::radians(light.cutoffAngleDeg) * kSpotShadowFovMargin);
  f.projection = glm::perspective(f.fovRad, 1.0f, f.nearPlane, f.farPlane);
  f.viewProjection = f.projection * f.view;
  return f;
}

gpu::SpotLightBlockGpu spotLightBlock(const std::vector<SpotLight>& lights, const Aabb& bounds) {
  gpu::SpotLightBlockGpu block{};
  const size_t n = std::min<size_t>(lights.size(), ML_MAX_SPOT_LIGHTS);
  for (size_t i = 0; i < n; ++i) {
    const SpotLight& l = lights[i];
    const SpotShadowFrame f = spotShadowFrame(l, bounds);
    const float cutoff = glm::radians(l.cutoffAngleDeg), beam = glm::radians(l.beamWidthDeg);
    auto& g = block.lights[i];
    g.positionCosCutoff = glm::vec4(l.position, std::cos(cutoff));
    g.directionCosBeam = glm::vec4(glm::normalize(l.direction), std::cos(beam));
    g.intensityCutoff = glm::vec4(l.intensity, cutoff);
    g.beamNearFar = glm::vec4(beam, float(i), f.nearPlane, f.farPlane);
    g.viewProjection = f.viewProjection;
  }
  block.count = glm::ivec4(int(n), 0, 0, 0);
  return block;
}

}  // namespace ml
