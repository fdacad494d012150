// The desktop viewer: a GLFW window showing the renderer's display image, with an orbit/fly camera, hotkeys for
// each buffer and technique setting, shader reload and frame captures. Window code stays in engine/platform/.
#define GLFW_INCLUDE_NONE
#include <GLFW/glfw3.h>

#include <chrono>
#include <cmath>
#include <cstdio>
#include <ctime>

#include <glm/gtc/matrix_transform.hpp>

#include "Commands.h"
#include "Common.h"
#include "core/Error.h"
#include "core/Log.h"
#include "image/DisplayTransform.h"
#include "platform/Window.h"
#include "render/BuiltinProperties.h"
#include "scene/SceneLoader.h"

namespace ml::app {

namespace {
constexpr double kOrbitRadiansPerPixel = 0.005;
constexpr double kFlySpeedPerSceneRadius = 0.5;  // scene radii per second
constexpr double kExposureStep = 0.5;            // EV per key press
constexpr float kDollyPerScrollStep = 0.9f;

const char* kHotkeys = R"(viewer hotkeys:
  mouse left drag   orbit around the target        mouse right drag   look around (fly)
  W A S D / Q E     fly forward/left/back/right, down/up (Shift: faster)
  scroll            dolly towards / away from the target
  1 combined  2 direct  3 emission  4 albedo  5 normal  6 depth  7 light depth
  T                 next display view (Un-tone-mapped / ACES SDR)
  + / -             exposure up / down by 0.5 EV     0   exposure back to 0
  V                 toggle shadows in the direct pass (direct.shadows)
  R                 reset the camera to the scene's
  F5                reload shaders                   F12  save a capture (EXR + PNG) of this frame
  H                 print these hotkeys              Esc  quit
)";

const std::vector<std::string> kBufferKeys = {"combined", "direct", "emission", "albedo", "normal", "depth",
                                              "light_depth"};

struct FlyCamera {
  Camera camera;
  void orbit(double dx, double dy) {
    glm::vec3 offset = camera.position - camera.target;
    const glm::vec3 up = glm::normalize(camera.up);
    glm::mat4 yaw = glm::rotate(glm::mat4(1.0f), float(-dx * kOrbitRadiansPerPixel), up);
    offset = glm::vec3(yaw * glm::vec4(offset, 0.0f));
    const glm::vec3 right = glm::normalize(glm::cross(up, offset));
    glm::vec3 pitched = glm::vec3(glm::rotate(glm::mat4(1.0f), float(-dy * kOrbitRadiansPerPixel), right) *
                                  glm::vec4(offset, 0.0f));
    if (std::abs(glm::dot(glm::normalize(pitched), up)) < 0.995f) offset = pitched;  // not over the pole
    camera.position = camera.target + offset;
  }
  void look(double dx, double dy) {
    glm::vec3 forward = camera.target - camera.position;
    const float distance = glm::length(forward);
    const glm::vec3 up = glm::normalize(camera.up);
    forward = glm::vec3(glm::rotate(glm::mat4(1.0f), float(-dx * kOrbitRadiansPerPixel), up) *
                        glm::vec4(forward, 0.0f));
    const glm::vec3 right = glm::normalize(glm::cross(forward, up));
    glm::vec3 pitched = glm::vec3(glm::rotate(glm::mat4(1.0f), float(-dy * kOrbitRadiansPerPixel), right) *
                                  glm::vec4(forward, 0.0f));
    if (std::abs(glm::dot(glm::normalize(pitched), up)) < 0.995f) forward = pitched;
    camera.target = camera.position + glm::normalize(forward) * distance;
  }
  void move(const glm::vec3& localDelta) {
    const glm::vec3 forward = glm::normalize(camera.target - camera.position);
    const glm::vec3 right = glm::normalize(glm::cross(forward, camera.up));
    const glm::vec3 up = glm::normalize(camera.up);
    const glm::vec3 d = right * localDelta.x + up * localDelta.y + forward * localDelta.z;
    camera.position += d;
    camera.target += d;
  }
  void dolly(float factor) {
    const glm::vec3 offset = camera.position - camera.target;
    if (glm::length(offset) * factor > 1e-3f) camera.position = camera.target + offset * factor;
  }
};
}  // namespace

int viewCommand(int argc, char** argv) {
  Args args(argc, argv, 2);
  std::string scenePath;
  Settings overrides(builtinProperties());
  int maxFrames = 0;
  std::filesystem::path captureDir = "captures";
  while (!args.done()) {
    const std::string a = args.next();
    if (a == "--size") {
      const glm::ivec2 s = parseSize(args.value(a), "--size");
      overrides.set("render.size", nlohmann::json::array({s.x, s.y}), "--size");
    } else if (a == "--set") overrides.setFromString(args.value(a));
    else if (a == "--frames") maxFrames = args.intValue(a, 1, 1 << 30);
    else if (a == "--capture-dir") captureDir = args.value(a);
    else if (!a.empty() && a[0] == '-') throw InputError("command line", "", "unknown option " + a);
    else if (scenePath.empty()) scenePath = a;
    else throw InputError("command line", "", "unexpected argument \"" + a + "\"");
  }
  if (scenePath.empty()) throw InputError("command line", "", "view needs a SCENE.json");
  const Scene scene = loadScene(scenePath, builtinProperties());
  Settings settings = scene.render;
  settings.merge(overrides);
  const glm::ivec2 initial = settings.getInt2("render.size");

  Window window(initial.x, initial.y, "manylights - " + scenePath);
  Renderer renderer(scene, settings);
  FlyCamera fly{scene.camera};
  const float sceneRadius = std::max(scene.bounds().radius(), 0.1f);
  std::printf("%s", kHotkeys);
  std::fflush(stdout);

  bool captureRequested = false;
  auto setSetting = [&](const std::string& key, const nlohmann::json& value) {
    settings.set(key, value, "viewer", "");
    renderer.setSettings(settings);
  };
  window.onKey = [&](int key, int action, int) {
    if (action != GLFW_PRESS) return;
    if (key == GLFW_KEY_ESCAPE) window.requestClose();
    else if (key == GLFW_KEY_H) std::printf("%s", kHotkeys);
    else if (key >= GLFW_KEY_1 && key < GLFW_KEY_1 + int(kBufferKeys.size())) {
      setSetting("tonemap.source", kBufferKeys[size_t(key - GLFW_KEY_1)]);
      logInfo("showing ", kBufferKeys[size_t(key - GLFW_KEY_1)]);
    } else if (key == GLFW_KEY_T) {
      const auto& views = DisplayTransform::views();
      auto it = std::find(views.begin(), views.end(), settings.getEnum("tonemap.view"));
      const std::string next = (it == views.end() || it + 1 == views.end()) ? views.front() : *(it + 1);
      setSetting("tonemap.view", next);
      logInfo("display view: ", next);
    } else if (key == GLFW_KEY_EQUAL || key == GLFW_KEY_KP_ADD || key == GLFW_KEY_MINUS ||
               key == GLFW_KEY_KP_SUBTRACT || key == GLFW_KEY_0) {
      double ev = settings.getFloat("tonemap.exposure");
      ev = key == GLFW_KEY_0 ? 0.0 : ev + ((key == GLFW_KEY_MINUS || key == GLFW_KEY_KP_SUBTRACT) ? -1 : 1) * kExposureStep;
      setSetting("tonemap.exposure", std::clamp(ev, -20.0, 20.0));
      logInfo("exposure ", settings.getFloat("tonemap.exposure"), " EV");
    } else if (key == GLFW_KEY_V) {
      setSetting("direct.shadows", !settings.getBool("direct.shadows"));
      logInfo("direct.shadows = ", settings.getBool("direct.shadows") ? "true" : "false");
    } else if (key == GLFW_KEY_R) {
      fly.camera = scene.camera;
    } else if (key == GLFW_KEY_F5) {
      logInfo(renderer.reloadShaders() ? "shaders reloaded" : "shader reload failed; keeping the old ones");
    } else if (key == GLFW_KEY_F12) {
      captureRequested = true;
    }
  };
  window.onScroll = [&](double, double dy) { fly.dolly(std::pow(kDollyPerScrollStep, float(dy))); };

  glm::dvec2 lastCursor = window.cursorPosition();
  auto last = std::chrono::steady_clock::now();
  int frames = 0;
  double titleTimer = 0.0;
  while (!window.shouldClose()) {
    window.pollEvents();
    const auto now = std::chrono::steady_clock::now();
    const double dt = std::chrono::duration<double>(now - last).count();
    last = now;
    const glm::dvec2 cursor = window.cursorPosition();
    const glm::dvec2 delta = cursor - lastCursor;
    lastCursor = cursor;
    if (window.mouseButtonDown(GLFW_MOUSE_BUTTON_LEFT)) fly.orbit(delta.x, delta.y);
    if (window.mouseButtonDown(GLFW_MOUSE_BUTTON_RIGHT)) fly.look(delta.x, delta.y);
    const float speed = float(kFlySpeedPerSceneRadius * sceneRadius * dt *
                              (window.keyDown(GLFW_KEY_LEFT_SHIFT) ? 4.0 : 1.0));
    glm::vec3 move(0.0f);
    if (window.keyDown(GLFW_KEY_W)) move.z += speed;
    if (window.keyDown(GLFW_KEY_S)) move.z -= speed;
    if (window.keyDown(GLFW_KEY_D)) move.x += speed;
    if (window.keyDown(GLFW_KEY_A)) move.x -= speed;
    if (window.keyDown(GLFW_KEY_E)) move.y += speed;
    if (window.keyDown(GLFW_KEY_Q)) move.y -= speed;
    if (move != glm::vec3(0.0f)) fly.move(move);

    const glm::ivec2 fb = window.framebufferSize();
    if (fb.x > 0 && fb.y > 0 && fb != settings.getInt2("render.size"))
      setSetting("render.size", nlohmann::json::array({fb.x, fb.y}));
    const FrameTimings t = renderer.render(fly.camera, unsigned(frames), double(frames) / 60.0);
    if (captureRequested) {
      captureRequested = false;
      const std::time_t stamp = std::time(nullptr);
      char name[64];
      std::strftime(name, sizeof(name), "view_%Y%m%d_%H%M%S", std::localtime(&stamp));
      writeImageOutput(captureDir / (std::string(name) + ".exr"), renderer, {});
      writeImageOutput(captureDir / (std::string(name) + ".png"), renderer, {});
      logInfo("saved ", (captureDir / name).string(), ".exr/.png");
    }
    renderer.presentToDefaultFramebuffer(fb);
    window.swapBuffers();
    ++frames;
    titleTimer += dt;
    if (titleTimer > 0.5 || frames == 1) {
      titleTimer = 0.0;
      std::string title = "manylights  " + settings.getEnum("tonemap.source") + "  |  gpu " +
                          std::to_string(int(std::lround(t.gpuTotalMs))) + " ms:";
      for (const auto& [name, ms] : t.passMs) title += " " + name + " " + std::to_string(int(std::lround(ms)));
      window.setTitle(title);
    }
    if (maxFrames > 0 && frames >= maxFrames) break;
  }
  logInfo("viewer: ", frames, " frame(s)");
  return kExitOk;
}

}  // namespace ml::app
