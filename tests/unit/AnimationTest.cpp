// Keyframed animation (scene/Animation.h, scene/ScenePose.h): interpolation against closed forms, holding and
// looping outside the keys, slerp, and a loaded scene posed at a time (what moved, where it went).
#include <gtest/gtest.h>

#include <cmath>

#include <glm/gtc/matrix_transform.hpp>

#include "SceneTestUtil.h"
#include "scene/SceneLoader.h"
#include "scene/ScenePose.h"
#include "scene/Shapes.h"

namespace ml {
namespace {

using test::sceneTestRegistry;
using test::TempDir;

Vec3Track track(std::vector<double> times, std::vector<glm::vec3> values, Interpolation i = Interpolation::Linear,
                bool loop = false) {
  Vec3Track t;
  t.times = std::move(times);
  t.values = std::move(values);
  t.interpolation = i;
  t.loop = loop;
  return t;
}

void expectNear(const glm::vec3& a, const glm::vec3& b, float tol = 1e-6f) {
  EXPECT_NEAR(a.x, b.x, tol);
  EXPECT_NEAR(a.y, b.y, tol);
  EXPECT_NEAR(a.z, b.z, tol);
}

TEST(AnimationTrack, LinearBetweenKeysExactAtKeysHeldOutside) {
  const Vec3Track t = track({1.0, 3.0, 4.0}, {{0, 0, 0}, {2, 4, -2}, {2, 0, 0}});
  EXPECT_EQ(t.at(1.0), glm::vec3(0, 0, 0));
  EXPECT_EQ(t.at(3.0), glm::vec3(2, 4, -2));
  EXPECT_EQ(t.at(4.0), glm::vec3(2, 0, 0));
  expectNear(t.at(2.0), {1, 2, -1});
  expectNear(t.at(3.25), {2, 3, -1.5f});
  EXPECT_EQ(t.at(-5.0), glm::vec3(0, 0, 0));  // before the first key: held
  EXPECT_EQ(t.at(9.0), glm::vec3(2, 0, 0));   // after the last: held
}

TEST(AnimationTrack, StepHoldsEachKeyUntilTheNext) {
  const Vec3Track t = track({0.0, 1.0, 2.0}, {{1, 0, 0}, {2, 0, 0}, {3, 0, 0}}, Interpolation::Step);
  EXPECT_EQ(t.at(0.0).x, 1.0f);
  EXPECT_EQ(t.at(0.999).x, 1.0f);
  EXPECT_EQ(t.at(1.0).x, 2.0f);
  EXPECT_EQ(t.at(1.5).x, 2.0f);
  EXPECT_EQ(t.at(2.5).x, 3.0f);
}

TEST(AnimationTrack, LoopWrapsTimeIntoTheKeysPeriod) {
  const Vec3Track t = track({1.0, 2.0, 3.0}, {{0, 0, 0}, {1, 0, 0}, {0, 0, 0}}, Interpolation::Linear, true);
  EXPECT_DOUBLE_EQ(t.localTime(3.5), 1.5);
  EXPECT_DOUBLE_EQ(t.localTime(0.5), 2.5);   // before the first key: wrapped too
  EXPECT_DOUBLE_EQ(t.localTime(-2.5), 1.5);  // period 2
  expectNear(t.at(3.5), {0.5f, 0, 0});
  expectNear(t.at(11.25), {0.25f, 0, 0});  // 11.25 is 1.25 in the period [1, 3)
  // A looping track of one key is constant.
  EXPECT_EQ(track({0.0}, {{4, 5, 6}}, Interpolation::Linear, true).at(123.0), glm::vec3(4, 5, 6));
}

TEST(AnimationTransform, SlerpHalfwayIsTheHalfAngleAboutTheSameAxis) {
  TransformValue a, b;
  a.rotation = glm::angleAxis(glm::radians(10.0f), glm::vec3(0, 1, 0));
  b.rotation = glm::angleAxis(glm::radians(110.0f), glm::vec3(0, 1, 0));
  b.translate = {2, 0, 0};
  b.scale = {1, 3, 1};
  const TransformValue h = interpolate(a, b, 0.5f);
  EXPECT_NEAR(glm::degrees(glm::angle(h.rotation)), 60.0f, 1e-3f);
  expectNear(glm::axis(h.rotation), {0, 1, 0}, 1e-5f);
  expectNear(h.translate, {1, 0, 0});
  expectNear(h.scale, {1, 2, 1});
  // The short way round: from 170° to -170° about z passes through 180°, not 0°.
  a.rotation = glm::angleAxis(glm::radians(170.0f), glm::vec3(0, 0, 1));
  b.rotation = glm::angleAxis(glm::radians(-170.0f), glm::vec3(0, 0, 1));
  const glm::vec3 x = glm::mat3_cast(interpolate(a, b, 0.5f).rotation) * glm::vec3(1, 0, 0);
  expectNear(x, {-1, 0, 0}, 1e-5f);
  // Exactly the keys at f = 0 and 1.
  EXPECT_TRUE(interpolate(a, b, 0.0f) == a);
  EXPECT_TRUE(interpolate(a, b, 1.0f) == b);
}

TEST(AnimationTransform, MatrixIsTheStaticTransformsComposition) {
  TransformValue v;
  v.translate = {0.3f, -1.0f, 2.0f};
  v.rotation = glm::angleAxis(glm::radians(37.0f), glm::normalize(glm::vec3(1, 2, 3)));
  v.scale = {2.0f, 0.5f, 1.5f};
  const glm::mat4 m = v.matrix();
  const glm::mat4 want = composeTransform(v.translate, glm::vec3(1, 2, 3), 37.0f, v.scale);
  for (int c = 0; c < 4; ++c)
    for (int r = 0; r < 4; ++r) EXPECT_NEAR(m[c][r], want[c][r], 1e-5f) << c << "," << r;
}

const char* kScene = R"({
  "camera": {"position": [0, 1, 4], "target": [0, 1, 0], "up": [0, 1, 0], "fov_y_deg": 40,
             "animation": {"fov_y_deg": {"keys": [{"time": 0, "value": 40}, {"time": 2, "value": 60}]}}},
  "materials": {"white": {"albedo": [0.8, 0.8, 0.8]}},
  "objects": [
    {"type": "quad", "material": "white", "size": [2, 2], "transform": {"rotate_deg": [1, 0, 0, -90]}},
    {"type": "box", "name": "mover", "material": "white", "size": [0.2, 0.2, 0.2],
     "animation": {"transform": {"keys": [{"time": 0, "value": {"translate": [0, 0.1, 0]}},
                                          {"time": 2, "value": {"translate": [4, 0.1, 0], "rotate_deg": [0, 1, 0, 90]}}]}}}
  ],
  "lights": [{"type": "spot", "position": [0, 2, 0], "target": [0, 0, 0], "intensity": [1, 1, 1],
              "cutoff_angle_deg": 30, "beam_width_deg": 20,
              "animation": {"position": {"keys": [{"time": 0, "value": [0, 2, 0]}, {"time": 2, "value": [1, 2, 0]}],
                                         "interpolation": "step"}}}],
  "duration": 2
})";

TEST(AnimationScene, LoadsPosesAndReportsWhatMoved) {
  TempDir dir;
  const Scene loaded = loadScene(dir.write("s.json", kScene), sceneTestRegistry());
  ASSERT_TRUE(loaded.animated());
  EXPECT_EQ(loaded.duration, 2.0);
  ASSERT_EQ(loaded.objects.size(), 2u);
  EXPECT_FALSE(loaded.objects[0].animation);
  ASSERT_TRUE(loaded.objects[1].animation);
  EXPECT_EQ(loaded.meshes[1].object, 1);
  EXPECT_EQ(loaded.meshes[1].objectPositions.size(), loaded.meshes[1].positions.size());
  EXPECT_TRUE(loaded.meshes[0].objectPositions.empty());  // static meshes are baked only
  // The bounds cover every place the box goes (x up to 4 + its half-diagonal).
  EXPECT_GE(loaded.bounds().hi.x, 4.1f);

  Scene s = loaded;
  const glm::vec3 before = s.meshes[1].positions[0];
  const SceneChanges c1 = poseScene(s, 1.0);
  EXPECT_TRUE(c1.objects);
  EXPECT_FALSE(c1.lights);  // the light's position steps at t = 2
  EXPECT_EQ(s.geometryVersion, loaded.geometryVersion + 1);
  const glm::mat4 m = interpolate(loaded.objects[1].animation->values[0], loaded.objects[1].animation->values[1], 0.5f).matrix();
  expectNear(s.meshes[1].positions[0], glm::vec3(m * glm::vec4(loaded.meshes[1].objectPositions[0], 1.0f)));
  EXPECT_NE(s.meshes[1].positions[0], before);
  EXPECT_EQ(cameraAt(s, 1.0).fovYDeg, 50.0f);

  const SceneChanges same = poseScene(s, 1.0);  // the same time again: nothing moved
  EXPECT_FALSE(same.any());
  const SceneChanges c2 = poseScene(s, 2.5);
  EXPECT_TRUE(c2.lights);
  EXPECT_EQ(s.lights[0].position, glm::vec3(1, 2, 0));
  // A moved light keeps aiming at its own static target.
  expectNear(s.lights[0].direction, glm::normalize(glm::vec3(-1, -2, 0)));
}

}  // namespace
}  // namespace ml
