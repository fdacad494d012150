#pragma once
// How each spot light's shadow map is set up (shared by light_shadow, which renders it, and direct, which reads
// it), and the std140 light block for the shaders.
#include <vector>

#include <glm/glm.hpp>

#include "scene/Scene.h"
#include "shared/Lights.h"

namespace ml {

struct SpotShadowFrame {
  glm::mat4 view{1.0f}, projection{1.0f}, viewProjection{1.0f};
  float nearPlane = 0.01f, farPlane = 10.0f;  // metres
  float fovRad = 1.0f;                        // full field of view of the (square) map
};

// Frustum margin beyond the cutoff cone: the cone's edge falls inside the map, not on its last texel.
inline constexpr float kSpotShadowFovMargin = float(ML_SPOT_SHADOW_FOV_MARGIN);
// Near plane as a fraction of the far plane (depth precision of the perspective map), never below 1 mm.
inline constexpr float kSpotShadowNearFraction = 1e-4f;
inline constexpr float kSpotShadowMinNear = 1e-3f;

SpotShadowFrame spotShadowFrame(const SpotLight& light, const Aabb& sceneBounds);
gpu::SpotLightBlockGpu spotLightBlock(const std::vector<SpotLight>& lights, const Aabb& sceneBounds);

}  // namespace ml
