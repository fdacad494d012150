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
#include <functional>
#include <map>

#include <glm/gtc/matrix_transform.hpp>

#include "Commands.h"
#include "Hud.h"
#include "Common.h"
#include "core/Error.h"
#include "core/Log.h"
#include "image/DisplayTransform.h"
#include "platform/Window.h"
#include "render/BuiltinPasses.h"
#include "render/BuiltinProperties.h"
#include "scene/SceneLoader.h"
#include "scene/ScenePose.h"
#include "passes/common/ManyLightMath.h"
#include "passes/common/VplSlots.h"

namespace ml::app {

namespace {
constexpr double kOrbitRadiansPerPixel = 0.005;
constexpr double kFlySpeedPerSceneRadius = 0.5;  // scene radii per second
constexpr double kExposureStep = 0.5;            // EV per key press
constexpr float kDollyPerScrollStep = 0.9f;
constexpr double kFlySpeedPerScrollStep = 1.25;  // while flying (right button held), the wheel scales the fly speed
constexpr double kMaxClockStep = 0.1;  // s: the animation clock advances by the frame time, at most this a frame
constexpr int kVplCountFactor = 2;             // ] and [ multiply / divide vpl_sample.count by this
constexpr double kBoundFactor = 2.0;           // . and , multiply / divide vpl_gather.bound by this
constexpr double kBoundFromInfinity = 64.0;    // 1/m²: where , goes from "inf" (bounding radius 1/8 m)
constexpr double kBoundToInfinity = 1e6;       // 1/m²: . past this goes to "inf" (radius 1 mm: no clamping left)
constexpr double kBoundFromZero = 1.0 / 64.0;  // 1/m²: where . goes from 0 (radius 8 m)

const char* kMouseHelp = R"(viewer hotkeys:
  mouse left drag   orbit around the target        mouse right drag   look around (fly)
  W A S D / Q E     fly forward/left/back/right, down/up (Shift: faster)
  scroll            dolly towards / away from the target (right button held: fly speed x1.25 / step)
)";

// The buffer keys: every pass's debug views that name a key (PassDescriptor.h), in registration order.
std::map<char, std::vector<PassRegistry::View>> bufferKeys() {
  std::map<char, std::vector<PassRegistry::View>> keys;
  for (const PassRegistry::View& v : builtinPasses().views())
    if (v.info.key) keys[v.info.key].push_back(v);
  return keys;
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

// --keys: characters, and named keys in braces: {F1} .. {F12}, {Space}, {Esc}; {Wait} presses nothing that frame.
std::vector<int> parseKeys(const std::string& text) {
  std::vector<int> out;
  for (size_t i = 0; i < text.size(); ++i) {
    if (text[i] != '{') {
      out.push_back(keyOfCharacter(text[i]));
      continue;
    }
    const size_t end = text.find('}', i);
    if (end == std::string::npos) throw InputError("command line", "", "--keys: \"{\" without \"}\"");
    const std::string name = text.substr(i + 1, end - i - 1);
    int key = -2;
    if (name == "Wait") key = GLFW_KEY_UNKNOWN;
    else if (name == "Space") key = GLFW_KEY_SPACE;
    else if (name == "Esc") key = GLFW_KEY_ESCAPE;
    else if (name.size() >= 2 && name[0] == 'F' && std::all_of(name.begin() + 1, name.end(), ::isdigit)) {
      const int n = std::stoi(name.substr(1));
      if (n >= 1 && n <= 12) key = GLFW_KEY_F1 + n - 1;
    }
    if (key == -2)
      throw InputError("command line", "",
                       "--keys: unknown key {" + name + "} (named keys: {F1} .. {F12}, {Space}, {Esc}, {Wait})");
    out.push_back(key);
    i = end;
  }
  return out;
}

std::string boundText(float b) {
  if (std::isinf(b)) return "inf (no clamping)";
  if (b <= 0.0f) return "0 (all transport is residual)";
  return concat(b, " 1/m^2 (bounding radius ", 1.0 / std::sqrt(double(b)), " m)");
}

// The camera as the scene format writes it (and the scene time it was at).
nlohmann::json cameraJson(const Camera& c, double time) {
  auto v = [](const glm::vec3& p) { return nlohmann::json::array({p.x, p.y, p.z}); };
  return {{"camera", {{"position", v(c.position)}, {"target", v(c.target)}, {"up", v(c.up)}, {"fov_y_deg", c.fovYDeg}}},
          {"time", time}};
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
  bool noHud = false;
  bool accumulateStill = true;  // progressive refinement while nothing changes
  while (!args.done()) {
    const std::string a = args.next();
    if (a == "--size") {
      const glm::ivec2 s = parseSize(args.value(a), "--size");
      overrides.set("render.size", nlohmann::json::array({s.x, s.y}), "--size");
    } else if (a == "--set") overrides.setFromString(args.value(a));
    else if (a == "--frames") maxFrames = args.intValue(a, 1, 1 << 30);
    else if (a == "--capture-dir") captureDir = args.value(a);
    else if (a == "--no-hud") noHud = true;
    else if (a == "--no-accumulate") accumulateStill = false;
    else if (a == "--keys") {
      for (const int key : parseKeys(args.value(a))) scriptedKeys.push_back(key);
    }
    else if (!a.empty() && a[0] == '-') throw InputError("command line", "", "unknown option " + a);
    else if (scenePath.empty()) scenePath = a;
    else throw InputError("command line", "", "unexpected argument \"" + a + "\"");
  }
  if (scenePath.empty()) throw InputError("command line", "", "view needs a SCENE.json");
  const Scene scene = loadScene(scenePath, builtinProperties());
  Settings settings = scene.render;
  // The viewer recomputes only what a frame changes (the camera moving alone keeps the VPLs) unless told otherwise.
  if (!settings.has("render.incremental") && !overrides.has("render.incremental"))
    settings.set("render.incremental", true, "viewer", "");
  settings.merge(overrides);
  const glm::ivec2 initial = settings.getInt2("render.size");

  Window window(initial.x, initial.y, "manylights - " + scenePath);
  Renderer renderer(scene, settings);
  FlyCamera fly{scene.camera};
  // The scene's clock: plays for an animated scene (Space pauses); the camera follows an animated camera until the
  // mouse or the fly keys take it over (R gives it back).
  double sceneTime = 0.0;
  bool playing = scene.animated();
  bool followCamera = scene.cameraAnimation.any();
  double playbackSpeed = 1.0;
  bool dragOnHud = false, wasDragging = false;
  const float sceneRadius = std::max(scene.bounds().radius(), 0.1f);
  std::string hotkeys;
  const auto keys = bufferKeys();
  Hud hud(window);
  renderer.setProgressive(accumulateStill);
  if (noHud) hud.visible = false;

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
  // The hotkeys, as data: the keys, what the help says, and the action (a key of the table is pressed: its action
  // runs with that key). The printed help, the HUD's hotkey list and --keys all come from this table.
  struct Hotkey {
    std::vector<int> keys;
    std::string label, help;
    std::function<void(int key)> action;
  };
  std::vector<Hotkey> table;
  auto toggle = [&](const std::string& k, std::function<std::string()> note = nullptr) {
    return [&, k, note](int) {
      setSetting(k, !settings.getBool(k));
      logInfo(k, " = ", settings.getBool(k) ? "true" : "false", settings.getBool(k) && note ? note() : std::string());
    };
  };
  table.push_back({{GLFW_KEY_T}, "T", "next display view (Un-tone-mapped / ACES SDR)", [&](int) {
                     const auto& views = DisplayTransform::views();
                     auto it = std::find(views.begin(), views.end(), settings.getEnum("tonemap.view"));
                     const std::string next = (it == views.end() || it + 1 == views.end()) ? views.front() : *(it + 1);
                     setSetting("tonemap.view", next);
                     logInfo("display view: ", next);
                   }});
  table.push_back({{GLFW_KEY_EQUAL, GLFW_KEY_KP_ADD, GLFW_KEY_MINUS, GLFW_KEY_KP_SUBTRACT, GLFW_KEY_0}, "+ / - / 0",
                   "exposure up / down by 0.5 EV / back to 0 (tonemap.exposure)", [&](int key) {
                     double ev = settings.getFloat("tonemap.exposure");
                     ev = key == GLFW_KEY_0 ? 0.0
                                            : ev + ((key == GLFW_KEY_MINUS || key == GLFW_KEY_KP_SUBTRACT) ? -1 : 1) *
                                                       kExposureStep;
                     setSetting("tonemap.exposure", std::clamp(ev, -20.0, 20.0));
                     logInfo("exposure ", settings.getFloat("tonemap.exposure"), " EV");
                   }});
  table.push_back({{GLFW_KEY_V}, "V", "toggle shadows in the direct pass (direct.shadows)", toggle("direct.shadows")});
  table.push_back({{GLFW_KEY_I}, "I", "toggle indirect light from VPLs (vpl_gather.enabled)",
                   toggle("vpl_gather.enabled", indirectNote)});
  table.push_back({{GLFW_KEY_RIGHT_BRACKET, GLFW_KEY_LEFT_BRACKET}, "] / [", "VPL count x2 / /2 (vpl_sample.count)",
                   [&](int key) {
                     const PropertySpec& spec = *builtinProperties().find("vpl_sample.count");
                     const long n = settings.getInt("vpl_sample.count");
                     const long next = key == GLFW_KEY_RIGHT_BRACKET ? n * kVplCountFactor : n / kVplCountFactor;
                     setSetting("vpl_sample.count", int(std::clamp(next, long(spec.minValue), long(spec.maxValue))));
                     logInfo("vpl_sample.count = ", settings.getInt("vpl_sample.count"), indirectNote());
                   }});
  table.push_back({{GLFW_KEY_PERIOD, GLFW_KEY_COMMA}, ". / ,",
                   "bound b x2 / /2 (vpl_gather.bound; \",\" from inf goes to 64, \".\" past 1e6 to inf)", [&](int key) {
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
                   }});
  table.push_back({{GLFW_KEY_P}, "P",
                   "toggle the VPLs drawn as points (vpl_overlay.show; bounce 1 yellow, 2 cyan, 3 magenta, 4 white)",
                   toggle("vpl_overlay.show", indirectNote)});
  table.push_back({{GLFW_KEY_K, GLFW_KEY_J}, "K / J", "bias compensation iterations +1 / -1 (ssbc.iterations, 0 - 4)",
                   [&](int key) {
                     const int n = std::clamp(settings.getInt("ssbc.iterations") + (key == GLFW_KEY_K ? 1 : -1), 0,
                                              int(builtinProperties().find("ssbc.iterations")->maxValue));
                     setSetting("ssbc.iterations", n);
                     logInfo("ssbc.iterations = ", n, ssbcNote());
                   }});
  table.push_back({{GLFW_KEY_G}, "G", "VPL visibility: exact -> imperfect -> micro-rendered shadow maps (vpl_gather.visibility)",
                   [&](int) {
                     const std::string mode = settings.getEnum("vpl_gather.visibility");
                     const std::string next = mode == "exact" ? "ism" : mode == "ism" ? "micro" : "exact";
                     setSetting("vpl_gather.visibility", next);
                     logInfo("vpl_gather.visibility = ", next, indirectNote());
                   }});
  table.push_back({{GLFW_KEY_X}, "X", "ISM points per map x2, 16384 wraps to 1024 (ism.points_per_map)", [&](int) {
                     const PropertySpec& spec = *builtinProperties().find("ism.points_per_map");
                     const int n = settings.getInt("ism.points_per_map") * 2;
                     setSetting("ism.points_per_map", n > int(spec.maxValue) ? int(spec.minValue) : n);
                     logInfo("ism.points_per_map = ", settings.getInt("ism.points_per_map"),
                             hasPass("ism") ? std::string() : std::string(" (visibility is not ism: G switches to it)"));
                   }});
  for (const bool integrator : {true, false})
    table.push_back({{integrator ? GLFW_KEY_Z : GLFW_KEY_Y}, integrator ? "Z" : "Y",
                     integrator ? "media single scattering: brute <-> epipolar (media.integrator)"
                                : "media transmittance toward the lights: avsm <-> raymarch (media.transmittance)",
                     [&, integrator](int) {
                       const std::string k = integrator ? "media.integrator" : "media.transmittance";
                       const std::string next = integrator ? (settings.getEnum(k) == "brute" ? "epipolar" : "brute")
                                                           : (settings.getEnum(k) == "avsm" ? "raymarch" : "avsm");
                       setSetting(k, next);
                       logInfo(k, " = ", next, scene.media.empty() ? " (the scene has no media)" : "");
                     }});
  table.push_back({{GLFW_KEY_R}, "R", "reset the camera to the scene's (an animated camera: follow it again)", [&](int) {
                     fly.camera = cameraAt(scene, sceneTime);
                     followCamera = scene.cameraAnimation.any();
                   }});
  table.push_back({{GLFW_KEY_SPACE}, "Space", "play / pause the scene's animation", [&](int) {
                     playing = !playing;
                     logInfo(playing ? "playing" : "paused", " at t = ", sceneTime, " s",
                             scene.animated() ? "" : " (the scene has no animation)");
                   }});
  table.push_back({{GLFW_KEY_C}, "Shift+C", "print the camera as scene JSON (and copy it to the clipboard)", nullptr});
  table.push_back({{GLFW_KEY_F1}, "F1", "show / hide the HUD", [&](int) {
                     hud.visible = !hud.visible;
                     logInfo("HUD ", hud.visible ? "shown" : "hidden");
                   }});
  table.push_back({{GLFW_KEY_F5}, "F5", "reload shaders", [&](int) {
                     logInfo(renderer.reloadShaders() ? "shaders reloaded" : "shader reload failed; keeping the old ones");
                   }});
  table.push_back({{GLFW_KEY_F12}, "F12", "save this frame: EXR + PNG + stats + camera JSON (no HUD in them)",
                   [&](int) { captureRequested = true; }});
  table.push_back({{GLFW_KEY_H}, "H", "show these hotkeys on screen (and print them)", [&](int) {
                     hud.showHotkeys = !hud.showHotkeys;
                     std::printf("%s", hotkeys.c_str());
                     std::fflush(stdout);
                   }});
  table.push_back({{GLFW_KEY_ESCAPE}, "Esc", "quit", [&](int) { window.requestClose(); }});
  // The buffer keys, generated from the passes' debug views: a key pressed again cycles its views.
  for (const auto& [viewKey, views] : keys) {
    std::string names;
    for (const auto& v : views) names += (names.empty() ? "" : " / ") + v.info.source;
    table.push_back({{int(viewKey)}, std::string(1, viewKey), names + ": " + views.front().info.meaning, [&](int key) {
                       const std::vector<PassRegistry::View>& list = keys.at(char(key));
                       const std::string current = settings.getEnum("tonemap.source");
                       size_t next = 0;
                       for (size_t i = 0; i < list.size(); ++i)
                         if (list[i].info.source == current) next = (i + 1) % list.size();
                       const PassRegistry::View& view = list[next];
                       setSetting("tonemap.source", view.info.source);
                       std::string note;
                       if (!hasPass(view.pass)) {
                         if (view.pass == "ssbc") note = ssbcNote();
                         else if (view.pass == "ism" || view.pass == "micro")
                           note = " (visibility is not " + view.pass + ": G cycles exact, ism, micro)";
                         else if (!hasPass("vpl_sample") && view.pass != "light_shadow" && view.pass != "direct")
                           note = indirectNote();
                         else note = " (pass \"" + view.pass + "\" is not in this frame: showing combined)";
                       }
                       logInfo("showing ", view.info.source, note);
                     }});
  }
  hotkeys = std::string(kMouseHelp);
  for (const Hotkey& h : table) {
    hotkeys += "  " + h.label + std::string(h.label.size() < 18 ? 18 - h.label.size() : 1, ' ') + h.help + "\n";
    hud.hotkeys.push_back({h.label, h.help});
  }
  hud.hotkeys.insert(hud.hotkeys.begin(), {{"mouse left / right drag", "orbit / look around (fly)"},
                                           {"W A S D / Q E", "fly (Shift: faster)"},
                                           {"scroll", "dolly towards / away from the target (right button held: fly speed)"}});
  std::printf("%s", hotkeys.c_str());
  std::fflush(stdout);
  bool shift = false;
  // Shift+C: the current camera as the scene's "camera" block, printed and put on the clipboard.
  auto printCamera = [&]() {
    const std::string text = "\"camera\": " + cameraJson(fly.camera, sceneTime)["camera"].dump();
    std::printf("%s\n", text.c_str());
    std::fflush(stdout);
    window.setClipboard(text);
    logInfo("camera copied to the clipboard");
  };
  auto handleKey = [&](int key) {
    if (key == GLFW_KEY_C && shift) {
      printCamera();
      return;
    }
    for (const Hotkey& h : table)
      if (h.action && std::find(h.keys.begin(), h.keys.end(), key) != h.keys.end()) {
        h.action(key);
        return;
      }
  };
  window.onKey = [&](int key, int action, int mods) {
    shift = (mods & GLFW_MOD_SHIFT) != 0;
    // Typing into the HUD (a settings field) is not a hotkey; F1 still hides it.
    if (action == GLFW_PRESS && (!hud.wantsKeyboard() || key == GLFW_KEY_F1)) handleKey(key);
  };
  double flySpeedFactor = 1.0;
  window.onScroll = [&](double, double dy) {
    if (hud.wantsMouse()) return;
    if (window.mouseButtonDown(GLFW_MOUSE_BUTTON_RIGHT)) {  // flying (right drag): the wheel sets the fly speed
      flySpeedFactor = std::clamp(flySpeedFactor * std::pow(kFlySpeedPerScrollStep, dy), 1.0 / 64.0, 64.0);
      logInfo("fly speed x", flySpeedFactor);
      return;
    }
    fly.dolly(std::pow(kDollyPerScrollStep, float(dy)));
    followCamera = false;
  };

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
    if (playing) sceneTime += std::min(dt, kMaxClockStep) * playbackSpeed;
    if (followCamera) fly.camera = cameraAt(scene, sceneTime);
    // A drag that starts on the HUD belongs to it (sliders, scrolling), not to the camera.
    const bool left = window.mouseButtonDown(GLFW_MOUSE_BUTTON_LEFT), right = window.mouseButtonDown(GLFW_MOUSE_BUTTON_RIGHT);
    if (!left && !right) dragOnHud = false;
    else if (!wasDragging) dragOnHud = hud.wantsMouse();
    wasDragging = left || right;
    if (!dragOnHud) {
      if ((left || right) && delta != glm::dvec2(0.0)) followCamera = false;
      if (left) fly.orbit(delta.x, delta.y);
      if (right) fly.look(delta.x, delta.y);
    }
    const float speed = float(kFlySpeedPerSceneRadius * sceneRadius * dt * flySpeedFactor *
                              (window.keyDown(GLFW_KEY_LEFT_SHIFT) ? 4.0 : 1.0));
    glm::vec3 move(0.0f);
    if (window.keyDown(GLFW_KEY_W)) move.z += speed;
    if (window.keyDown(GLFW_KEY_S)) move.z -= speed;
    if (window.keyDown(GLFW_KEY_D)) move.x += speed;
    if (window.keyDown(GLFW_KEY_A)) move.x -= speed;
    if (window.keyDown(GLFW_KEY_E)) move.y += speed;
    if (window.keyDown(GLFW_KEY_Q)) move.y -= speed;
    if (move != glm::vec3(0.0f)) {
      fly.move(move);
      followCamera = false;
    }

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
      t = renderer.render(fly.camera, unsigned(frames), sceneTime);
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
      nlohmann::json stats = statsJson(scene, renderer, window, t, 1);
      stats["accumulated_samples"] = renderer.progressive() ? renderer.accumulatedSamples() : 1;
      writeJsonFile(captureDir / (std::string(name) + ".stats.json"), stats);
      writeJsonFile(captureDir / (std::string(name) + ".camera.json"), cameraJson(fly.camera, sceneTime));
      logInfo("saved ", (captureDir / name).string(), ".exr/.png/.stats.json/.camera.json");
    }
    renderer.presentToDefaultFramebuffer(fb);
    {
      HudState state;
      state.settings = &settings;
      state.timings = &t;
      state.passes = renderer.passNames();
      state.glRenderer = window.renderer();
      state.size = fb;
      if (hasPass("vpl_sample")) {
        state.vpls = settings.getInt("vpl_sample.count");
        state.bounces = settings.getInt("vpl_sample.bounces");
        state.vplsPerBounce = manylight::vplCountsPerBounce(state.vpls, state.bounces);
        state.emitterVpls = emitterVplCount(renderer.scene(), settings);
        state.mediaVpls = mediaVplCount(renderer.scene(), settings);
      }
      state.accumulated = renderer.progressive() ? renderer.accumulatedSamples() : settings.getInt("render.samples");
      state.progressive = renderer.progressive();
      state.animated = scene.animated();
      state.playing = playing;
      state.time = sceneTime;
      state.duration = scene.duration;
      state.speed = playbackSpeed;
      HudActions actions;
      hud.draw(state, actions);
      for (const auto& [key, value] : actions.settings) {
        setSetting(key, value);
        logInfo(key, " = ", value.dump(), " (HUD)");
      }
      if (actions.togglePlay) {
        playing = !playing;
        logInfo(playing ? "playing" : "paused", " at t = ", sceneTime, " s (HUD)");
      }
      if (actions.seek) sceneTime = *actions.seek;
      if (actions.progressive) {
        renderer.setProgressive(*actions.progressive);
        logInfo("progressive refinement ", *actions.progressive ? "on" : "off", " (HUD)");
      }
      if (actions.speed) playbackSpeed = *actions.speed;
    }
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
