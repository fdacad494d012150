// The desktop viewer: a GLFW window showing the renderer's display image, with an orbit/fly camera, hotkeys for
// each buffer and technique setting, shader reload and frame captures. Window code stays in engine/platform/.
#define GLFW_INCLUDE_NONE
#include <GLFW/glfw3.h>

#include <algorithm>
#include <cctype>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <ctime>
#include <map>

#include <glm/gtc/matrix_transform.hpp>

#include "Commands.h"
#include "Common.h"
#include "core/Error.h"
#include "core/Log.h"
#include "image/DisplayTransform.h"
#include "platform/Window.h"
#include "render/BuiltinPasses.h"
#include "render/BuiltinProperties.h"
#include "scene/SceneLoader.h"

namespace ml::app {

namespace {
constexpr double kOrbitRadiansPerPixel = 0.005;
constexpr double kFlySpeedPerSceneRadius = 0.5;  // scene radii per second
constexpr double kExposureStep = 0.5;            // EV per key press
constexpr float kDollyPerScrollStep = 0.9f;
constexpr int kVplCountFactor = 2;             // ] and [ multiply / divide vpl_sample.count by this
constexpr double kBoundFactor = 2.0;           // . and , multiply / divide vpl_gather.bound by this
constexpr double kBoundFromInfinity = 64.0;    // 1/m²: where , goes from "inf" (bounding radius 1/8 m)
constexpr double kBoundToInfinity = 1e6;       // 1/m²: . past this goes to "inf" (radius 1 mm: no clamping left)
constexpr double kBoundFromZero = 1.0 / 64.0;  // 1/m²: where . goes from 0 (radius 8 m)

const char* kHotkeys = R"(viewer hotkeys:
  mouse left drag   orbit around the target        mouse right drag   look around (fly)
  W A S D / Q E     fly forward/left/back/right, down/up (Shift: faster)
  scroll            dolly towards / away from the target
  T                 next display view (Un-tone-mapped / ACES SDR)
  + / -             exposure up / down by 0.5 EV     0   exposure back to 0
  V                 toggle shadows in the direct pass (direct.shadows)
  I                 toggle indirect light from VPLs (vpl_gather.enabled)
  ] / [             VPL count x2 / /2 (vpl_sample.count)
  . / ,             bound b x2 / /2 (vpl_gather.bound; "," from inf goes to 64, "." past 1e6 to inf)
  P                 toggle the VPLs drawn as points (vpl_overlay.show; bounce 1 yellow, 2 cyan, 3 magenta, 4 white)
  K / J             bias compensation iterations +1 / -1 (ssbc.iterations, 0 - 4)
  G                 VPL visibility: exact -> imperfect -> micro-rendered shadow maps (vpl_gather.visibility)
  X                 ISM points per map x2, 16384 wraps to 1024 (ism.points_per_map)
  Z                 media single scattering: brute <-> epipolar (media.integrator)
  Y                 media transmittance toward the lights: avsm <-> raymarch (media.transmittance)
  R                 reset the camera to the scene's
  F5                reload shaders                   F12  save a capture (EXR + PNG) of this frame
  H                 print these hotkeys              Esc  quit
buffers (tonemap.source; generated from the passes' debug views, a key pressed again cycles its views):
)";

// The buffer keys: every pass's debug views that name a key (PassDescriptor.h), in registration order.
std::map<char, std::vector<PassRegistry::View>> bufferKeys() {
  std::map<char, std::vector<PassRegistry::View>> keys;
  for (const PassRegistry::View& v : builtinPasses().views())
    if (v.info.key) keys[v.info.key].push_back(v);
  return keys;
}

std::string bufferKeyHelp() {
  std::string out;
  for (const auto& [key, views] : bufferKeys()) {
    std::string names;
    for (const auto& v : views) names += (names.empty() ? "" : " / ") + v.info.source;
    out += concat("  ", key, "                 ", names, ": ", views.front().info.meaning, "\n");
  }
  return out;
}

// --keys: a character -> its GLFW key. GLFW's codes of printable keys are their US-layout ASCII (upper case).
int keyOfCharacter(char ch) {
  const char up = char(std::toupper(static_cast<unsigned char>(ch)));
  if ((up >= 'A' && up <= 'Z') || (up >= '0' && up <= '9')) return up;
  for (const int key : {GLFW_KEY_LEFT_BRACKET, GLFW_KEY_RIGHT_BRACKET, GLFW_KEY_COMMA, GLFW_KEY_PERIOD,
                        GLFW_KEY_MINUS, GLFW_KEY_EQUAL})
    if (key == up) return key;
  throw InputError("command line", "",
                   std::string("--keys: no hotkey for \"") + ch + "\" (letters, digits, [ ] , . - =)");
}

std::string boundText(float b) {
  if (std::isinf(b)) return "inf (no clamping)";
  if (b <= 0.0f) return "0 (all transport is residual)";
  return concat(b, " 1/m^2 (bounding radius ", 1.0 / std::sqrt(double(b)), " m)");
}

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
  std::vector<int> scriptedKeys;  // --keys: pressed one per frame, before it renders
  while (!args.done()) {
    const std::string a = args.next();
    if (a == "--size") {
      const glm::ivec2 s = parseSize(args.value(a), "--size");
      overrides.set("render.size", nlohmann::json::array({s.x, s.y}), "--size");
    } else if (a == "--set") overrides.setFromString(args.value(a));
    else if (a == "--frames") maxFrames = args.intValue(a, 1, 1 << 30);
    else if (a == "--capture-dir") captureDir = args.value(a);
    else if (a == "--keys") {
      for (const char ch : args.value(a)) scriptedKeys.push_back(keyOfCharacter(ch));
    }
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
  const std::string hotkeys = std::string(kHotkeys) + bufferKeyHelp();
  const auto keys = bufferKeys();
  std::printf("%s", hotkeys.c_str());
  std::fflush(stdout);

  bool captureRequested = false;
  Settings lastGoodSettings = settings;
  auto setSetting = [&](const std::string& key, const nlohmann::json& value) {
    settings.set(key, value, "viewer", "");
    renderer.setSettings(settings);
  };
  auto hasPass = [&](const std::string& name) {
    const std::vector<std::string> names = renderer.passNames();
    return std::find(names.begin(), names.end(), name) != names.end();
  };
  // Why a setting that needs the VPLs shows nothing (they are only there with lights and vpl_gather.enabled).
  auto indirectNote = [&]() -> std::string {
    if (hasPass("vpl_sample")) return "";
    return scene.lights.empty() ? " (the scene has no lights: no VPLs)" : " (indirect light is off: I turns it on)";
  };
  // Why the compensation shows nothing (ssbc runs with indirect light, iterations > 0 and a finite bound b > 0).
  auto ssbcNote = [&]() -> std::string {
    if (hasPass("ssbc")) return "";
    if (!hasPass("vpl_sample")) return indirectNote();
    if (settings.getInt("ssbc.iterations") == 0) return " (ssbc.iterations is 0: K adds one)";
    return " (the bound b is inf or 0: nothing is clamped, nothing to compensate)";
  };
  auto handleKey = [&](int key) {
    if (key == GLFW_KEY_ESCAPE) window.requestClose();
    else if (key == GLFW_KEY_H) std::printf("%s", hotkeys.c_str());
    else if (key >= 0 && key < 128 && keys.count(char(key))) {
      // GLFW's codes of printable keys are their US-layout ASCII (upper case), as the views' keys are.
      const std::vector<PassRegistry::View>& views = keys.at(char(key));
      const std::string current = settings.getEnum("tonemap.source");
      size_t next = 0;
      for (size_t i = 0; i < views.size(); ++i)
        if (views[i].info.source == current) next = (i + 1) % views.size();
      const PassRegistry::View& view = views[next];
      setSetting("tonemap.source", view.info.source);
      std::string note;
      if (!hasPass(view.pass)) {
        if (view.pass == "ssbc") note = ssbcNote();
        else if (view.pass == "ism" || view.pass == "micro")
          note = " (visibility is not " + view.pass + ": G cycles exact, ism, micro)";
        else if (!hasPass("vpl_sample") && view.pass != "light_shadow" && view.pass != "direct") note = indirectNote();
        else note = " (pass \"" + view.pass + "\" is not in this frame: showing combined)";
      }
      logInfo("showing ", view.info.source, note);
    } else if (key == GLFW_KEY_K || key == GLFW_KEY_J) {
      const int n = std::clamp(settings.getInt("ssbc.iterations") + (key == GLFW_KEY_K ? 1 : -1), 0,
                               int(builtinProperties().find("ssbc.iterations")->maxValue));
      setSetting("ssbc.iterations", n);
      logInfo("ssbc.iterations = ", n, ssbcNote());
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
    } else if (key == GLFW_KEY_I) {
      setSetting("vpl_gather.enabled", !settings.getBool("vpl_gather.enabled"));
      logInfo("vpl_gather.enabled = ", settings.getBool("vpl_gather.enabled") ? "true" : "false",
              settings.getBool("vpl_gather.enabled") ? indirectNote() : std::string());
    } else if (key == GLFW_KEY_RIGHT_BRACKET || key == GLFW_KEY_LEFT_BRACKET) {
      const PropertySpec& spec = *builtinProperties().find("vpl_sample.count");
      const long n = settings.getInt("vpl_sample.count");
      const long next = key == GLFW_KEY_RIGHT_BRACKET ? n * kVplCountFactor : n / kVplCountFactor;
      setSetting("vpl_sample.count", int(std::clamp(next, long(spec.minValue), long(spec.maxValue))));
      logInfo("vpl_sample.count = ", settings.getInt("vpl_sample.count"), indirectNote());
    } else if (key == GLFW_KEY_PERIOD || key == GLFW_KEY_COMMA) {
      const double b = settings.getFloat("vpl_gather.bound");
      nlohmann::json next;
      if (key == GLFW_KEY_PERIOD) {
        if (std::isinf(b) || b * kBoundFactor > kBoundToInfinity) next = "inf";
        else next = b > 0.0 ? b * kBoundFactor : kBoundFromZero;
      } else {
        next = std::isinf(b) ? kBoundFromInfinity : b / kBoundFactor;
      }
      setSetting("vpl_gather.bound", next);
      logInfo("vpl_gather.bound = ", boundText(settings.getFloat("vpl_gather.bound")), indirectNote());
    } else if (key == GLFW_KEY_G) {
      const std::string mode = settings.getEnum("vpl_gather.visibility");
      const std::string next = mode == "exact" ? "ism" : mode == "ism" ? "micro" : "exact";
      setSetting("vpl_gather.visibility", next);
      logInfo("vpl_gather.visibility = ", next, indirectNote());
    } else if (key == GLFW_KEY_X) {
      const PropertySpec& spec = *builtinProperties().find("ism.points_per_map");
      const int n = settings.getInt("ism.points_per_map") * 2;
      setSetting("ism.points_per_map", n > int(spec.maxValue) ? int(spec.minValue) : n);
      logInfo("ism.points_per_map = ", settings.getInt("ism.points_per_map"),
              hasPass("ism") ? std::string() : std::string(" (visibility is not ism: G switches to it)"));
    } else if (key == GLFW_KEY_P) {
      setSetting("vpl_overlay.show", !settings.getBool("vpl_overlay.show"));
      logInfo("vpl_overlay.show = ", settings.getBool("vpl_overlay.show") ? "true" : "false",
              settings.getBool("vpl_overlay.show") ? indirectNote() : std::string());
    } else if (key == GLFW_KEY_Z || key == GLFW_KEY_Y) {
      const bool integrator = key == GLFW_KEY_Z;
      const std::string k = integrator ? "media.integrator" : "media.transmittance";
      const std::string next = integrator ? (settings.getEnum(k) == "brute" ? "epipolar" : "brute")
                                          : (settings.getEnum(k) == "avsm" ? "raymarch" : "avsm");
      setSetting(k, next);
      logInfo(k, " = ", next, scene.media.empty() ? " (the scene has no media)" : "");
    } else if (key == GLFW_KEY_R) {
      fly.camera = scene.camera;
    } else if (key == GLFW_KEY_F5) {
      logInfo(renderer.reloadShaders() ? "shaders reloaded" : "shader reload failed; keeping the old ones");
    } else if (key == GLFW_KEY_F12) {
      captureRequested = true;
    }
  };
  window.onKey = [&](int key, int action, int) {
    if (action == GLFW_PRESS) handleKey(key);
  };
  window.onScroll = [&](double, double dy) { fly.dolly(std::pow(kDollyPerScrollStep, float(dy))); };

  glm::dvec2 lastCursor = window.cursorPosition();
  auto last = std::chrono::steady_clock::now();
  int frames = 0;
  size_t nextScriptedKey = 0;
  double titleTimer = 0.0;
  bool minimised = false;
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
    if (fb.x <= 0 || fb.y <= 0 || window.iconified()) {
      // Minimised (a 0x0 framebuffer on some platforms): nothing to render or present; wait for the window to
      // come back instead of spinning. Counted towards --frames so that a scripted run still ends.
      if (!minimised) logInfo("viewer: window minimised (framebuffer ", fb.x, "x", fb.y, "), not rendering");
      minimised = true;
      window.waitEvents(0.1);
      if (maxFrames > 0 && ++frames >= maxFrames) break;
      continue;
    }
    if (minimised) logInfo("viewer: window restored (framebuffer ", fb.x, "x", fb.y, ")");
    minimised = false;
    if (fb != settings.getInt2("render.size"))
      setSetting("render.size", nlohmann::json::array({fb.x, fb.y}));
    if (nextScriptedKey < scriptedKeys.size()) handleKey(scriptedKeys[nextScriptedKey++]);
    FrameTimings t;
    try {
      t = renderer.render(fly.camera, unsigned(frames), double(frames) / 60.0);
      lastGoodSettings = settings;
    } catch (const InputError& e) {
      // A combination of settings the renderer refuses (e.g. too many VPL shadow maps for one texture), reached
      // with the hotkeys: say why and go back to the last settings that rendered, instead of closing the viewer.
      // If those are what failed (the first frame), there is nothing to go back to.
      if (frames == 0 || settings.toJson() == lastGoodSettings.toJson()) throw;
      logError(e.what(), "; back to the previous settings");
      settings = lastGoodSettings;
      renderer.setSettings(settings);
      continue;
    }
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
      std::string title = "manylights  " + settings.getEnum("tonemap.source");
      if (hasPass("vpl_sample")) {
        const float b = settings.getFloat("vpl_gather.bound");
        title += "  |  " + std::to_string(settings.getInt("vpl_sample.count")) + " VPLs, b " +
                 (std::isinf(b) ? std::string("inf") : concat(b));
      }
      title += "  |  gpu " + std::to_string(int(std::lround(t.gpuTotalMs))) + " ms:";
      for (const auto& [name, ms] : t.passMs) title += " " + name + " " + std::to_string(int(std::lround(ms)));
      window.setTitle(title);
    }
    if (maxFrames > 0 && frames >= maxFrames) break;
  }
  logInfo("viewer: ", frames, " frame(s)");
  return kExitOk;
}

}  // namespace ml::app
