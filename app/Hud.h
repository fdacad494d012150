#pragma once
// The viewer's heads-up display (Dear ImGui 1.86, GLFW + OpenGL 3 backends): frame statistics (FPS, GPU time per
// pass as bars and the frame's history as a graph, VPL counts, GL renderer, resolution, accumulated samples), a
// settings panel generated from the settings registry (grouped by pass, ranges and units from the specs, applied
// live), a buffer-view selector generated from the render graph's debug views, an animation timeline and the
// hotkey list. It draws over the presented frame only: the renderer's images (F12, EXR layers) never contain it.
#include <chrono>
#include <deque>
#include <optional>
#include <functional>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "core/Properties.h"
#include "render/Renderer.h"

namespace ml {
class Window;
}

namespace ml::app {

struct HudHotkey {
  std::string keys;  // "G", "] / [", "F12"
  std::string help;
};

// What the HUD shows and may change this frame.
struct HudState {
  const Settings* settings = nullptr;
  const FrameTimings* timings = nullptr;
  std::vector<std::string> passes;  // the frame's passes, in order
  std::string glRenderer;
  glm::ivec2 size{0};
  int vpls = 0, bounces = 0;  // 0: no VPLs this frame
  std::vector<int> vplsPerBounce;
  int emitterVpls = 0, mediaVpls = 0;
  int accumulated = 1;        // samples in the shown image
  double time = 0.0, duration = 0.0, speed = 1.0;
  bool animated = false, playing = false;
  bool progressive = false;
};

struct HudActions {
  std::vector<std::pair<std::string, nlohmann::json>> settings;  // (key, value) to apply, in order
  bool togglePlay = false;
  std::optional<double> seek;   // a new scene time
  std::optional<double> speed;  // a new playback speed
  std::optional<bool> progressive;
};

class Hud {
 public:
  explicit Hud(Window& window);
  ~Hud();
  Hud(const Hud&) = delete;
  Hud& operator=(const Hud&) = delete;

  bool visible = true;       // F1
  bool showHotkeys = false;  // H
  std::vector<HudHotkey> hotkeys;

  // ImGui has the mouse / the keyboard this frame (a click on the HUD is not an orbit, typing is not a hotkey).
  bool wantsMouse() const;
  bool wantsKeyboard() const;
  // Builds and draws the HUD over what is in the default framebuffer; what the user changed goes to `actions`.
  void draw(const HudState& state, HudActions& actions);

 private:
  void statistics(const HudState& state);
  void controls(const HudState& state, HudActions& actions);
  void settingsPanel(const HudState& state, HudActions& actions);
  void hotkeyList();

  std::deque<float> mHistory;  // the last frames' total GPU ms
  uint64_t mLastGpuFrame = ~uint64_t(0);
  double mFps = 0.0;
  std::chrono::steady_clock::time_point mLastDraw{};
  std::string mFilter;
};

}  // namespace ml::app
