#pragma once
// Keyframed animation of a scene (README, "Animation"): a track per animated property, keys sorted by time,
// linear or step interpolation, optionally looping; rotations interpolate by quaternion slerp (shortest arc).
// Outside its keys a track holds the first or last value (or wraps, when it loops).
#include <cmath>
#include <optional>
#include <string>
#include <vector>

#include <glm/glm.hpp>
#include <glm/gtc/quaternion.hpp>

namespace ml {

// A transform as the scene format writes it (translate, rotate_deg, scale), with the rotation as a quaternion.
// matrix() = T · R · S, the same composition as the static "transform".
struct TransformValue {
  glm::vec3 translate{0.0f};
  glm::quat rotation{1.0f, 0.0f, 0.0f, 0.0f};
  glm::vec3 scale{1.0f};
  glm::mat4 matrix() const;
  bool operator==(const TransformValue& o) const {
    return translate == o.translate && rotation == o.rotation && scale == o.scale;
  }
};

enum class Interpolation { Linear, Step };

template <class T>
struct Track {
  std::vector<double> times;  // strictly increasing, seconds
  std::vector<T> values;      // one per time
  Interpolation interpolation = Interpolation::Linear;
  bool loop = false;
  T at(double t) const;
  // The time a looping track maps t to, in [times.front(), times.back()).
  double localTime(double t) const;
};

using TransformTrack = Track<TransformValue>;
using Vec3Track = Track<glm::vec3>;
using FloatTrack = Track<float>;

// Interpolation of two values at f in [0, 1]: componentwise for vectors, slerp for rotations. f = 0 gives a
// exactly and f = 1 gives b exactly (a frame at a key equals the static scene with the key's value).
glm::vec3 interpolate(const glm::vec3& a, const glm::vec3& b, float f);
float interpolate(float a, float b, float f);
TransformValue interpolate(const TransformValue& a, const TransformValue& b, float f);

template <class T>
double Track<T>::localTime(double t) const {
  if (!loop || times.size() < 2) return t;
  const double t0 = times.front(), period = times.back() - t0;
  double u = std::fmod(t - t0, period);
  if (u < 0.0) u += period;
  return t0 + u;
}

template <class T>
T Track<T>::at(double time) const {
  if (values.empty()) return T{};
  const double t = localTime(time);
  if (t <= times.front()) return values.front();
  if (t >= times.back()) return values.back();
  size_t k = 1;
  while (times[k] <= t) ++k;  // times[k - 1] <= t < times[k]
  if (interpolation == Interpolation::Step) return values[k - 1];
  const double f = (t - times[k - 1]) / (times[k] - times[k - 1]);
  return interpolate(values[k - 1], values[k], float(f));
}

// The animated properties of each kind of scene element (absent: the property does not move).
struct ObjectAnimation {
  std::optional<TransformTrack> transform;
};
struct LightAnimation {
  std::optional<Vec3Track> position, direction, target, intensity;
  std::optional<glm::vec3> staticTarget;  // the light's own "target": an animated position keeps aiming at it
  bool any() const { return position || direction || target || intensity; }
};
struct CameraAnimation {
  std::optional<Vec3Track> position, target;
  std::optional<FloatTrack> fovYDeg;
  bool any() const { return position || target || fovYDeg; }
};

}  // namespace ml
