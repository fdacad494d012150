#include "Hud.h"

#include <algorithm>
#include <cmath>
#include <cstdio>

#include <imgui.h>
#include <imgui_impl_glfw.h>
#include <imgui_impl_opengl3.h>

#include "platform/Window.h"
#include "render/BuiltinPasses.h"
#include "render/BuiltinProperties.h"

namespace ml::app {

namespace {
constexpr size_t kHistoryFrames = 120;
constexpr float kPanelWidth = 330.0f;
constexpr float kMargin = 8.0f;
// The settings toggled most, at the top of the controls (a click away): key and label.
const std::pair<const char*, const char*> kQuickToggles[] = {
    {"vpl_gather.enabled", "indirect light"},
    {"direct.shadows", "shadows"},
    {"vpl_overlay.show", "VPLs as points"},
};

std::string number(double v, int digits = 3) {
  char b[48];
  std::snprintf(b, sizeof(b), "%.*g", digits, v);
  return b;
}

void tooltip(const PropertySpec& spec) {
  if (!ImGui::IsItemHovered()) return;
  ImGui::BeginTooltip();
  ImGui::PushTextWrapPos(ImGui::GetFontSize() * 32.0f);
  ImGui::TextUnformatted(spec.key.c_str());
  ImGui::TextUnformatted(spec.help.c_str());
  if (!spec.unit.empty()) ImGui::Text("unit: %s", spec.unit.c_str());
  if (spec.type == PropertyType::Int || spec.type == PropertyType::Float)
    ImGui::Text("range: [%s, %s]", number(spec.minValue, 6).c_str(),
                std::isinf(spec.maxValue) ? "inf" : number(spec.maxValue, 6).c_str());
  ImGui::PopTextWrapPos();
  ImGui::EndTooltip();
}

// One setting's widget from its spec; a change is queued in `actions`.
void settingWidget(const PropertySpec& spec, const Settings& settings, HudActions& actions) {
  ImGui::PushID(spec.key.c_str());
  const std::string name = spec.key.substr(spec.key.find('.') + 1) + (spec.unit.empty() ? "" : " (" + spec.unit + ")");
  switch (spec.type) {
    case PropertyType::Bool: {
      bool v = settings.getBool(spec.key);
      if (ImGui::Checkbox(name.c_str(), &v)) actions.settings.emplace_back(spec.key, v);
      break;
    }
    case PropertyType::Enum: {
      const std::string current = settings.getEnum(spec.key);
      if (ImGui::BeginCombo(name.c_str(), current.c_str())) {
        for (const std::string& c : spec.choices)
          if (ImGui::Selectable(c.c_str(), c == current) && c != current) actions.settings.emplace_back(spec.key, c);
        ImGui::EndCombo();
      }
      break;
    }
    case PropertyType::Int: {
      const int current = settings.getInt(spec.key);
      if (!spec.choices.empty()) {  // only the listed values
        const std::string text = std::to_string(current);
        if (ImGui::BeginCombo(name.c_str(), text.c_str())) {
          for (const std::string& c : spec.choices)
            if (ImGui::Selectable(c.c_str(), c == text) && c != text) actions.settings.emplace_back(spec.key, std::stoi(c));
          ImGui::EndCombo();
        }
        break;
      }
      int v = current;
      const bool slider = spec.maxValue - spec.minValue <= 64.0;
      const bool changed = slider ? ImGui::SliderInt(name.c_str(), &v, int(spec.minValue), int(spec.maxValue))
                                  : ImGui::InputInt(name.c_str(), &v, 1, 100, ImGuiInputTextFlags_EnterReturnsTrue);
      v = std::clamp(v, int(spec.minValue), int(spec.maxValue));
      if (changed && v != current) actions.settings.emplace_back(spec.key, v);
      break;
    }
    case PropertyType::Float: {
      const double current = settings.getFloat(spec.key);
      const bool infinite = std::isinf(current);
      if (std::isinf(spec.maxValue)) {  // values up to inf: a number field and an "inf" box
        bool inf = infinite;
        if (ImGui::Checkbox("inf", &inf)) actions.settings.emplace_back(spec.key, inf ? nlohmann::json("inf")
                                                                                      : nlohmann::json(spec.defaultValue.is_number() ? spec.defaultValue.get<double>() : 1.0));
        ImGui::SameLine();
      }
      if (infinite) {
        ImGui::Text("%s = inf", name.c_str());
        break;
      }
      double v = current;
      const double lo = spec.minValue, hi = spec.maxValue;
      bool changed;
      if (std::isfinite(hi) && hi - lo <= 1e4) {
        const bool log = lo > 0.0 && hi / lo > 100.0;
        changed = ImGui::SliderScalar(name.c_str(), ImGuiDataType_Double, &v, &lo, &hi, "%.4g",
                                      log ? ImGuiSliderFlags_Logarithmic : 0);
      } else {
        changed = ImGui::InputDouble(name.c_str(), &v, 0.0, 0.0, "%.6g", ImGuiInputTextFlags_EnterReturnsTrue);
      }
      v = std::clamp(v, lo, std::isfinite(hi) ? hi : v);
      if (changed && v != current) actions.settings.emplace_back(spec.key, v);
      break;
    }
    case PropertyType::Int2: {
      const glm::ivec2 v = settings.getInt2(spec.key);
      ImGui::Text("%s = %d x %d", name.c_str(), v.x, v.y);  // render.size follows the window
      break;
    }
  }
  tooltip(spec);
  ImGui::PopID();
}
}  // namespace

Hud::Hud(Window& window) {
  IMGUI_CHECKVERSION();
  ImGui::CreateContext();
  ImGuiIO& io = ImGui::GetIO();
  io.IniFilename = nullptr;  // no imgui.ini next to the user's files: the layout is the same every start
  ImGui::StyleColorsDark();
  ImGui::GetStyle().Alpha = 0.92f;
  // install_callbacks: ImGui chains the window's own key / scroll callbacks, installed before it.
  ImGui_ImplGlfw_InitForOpenGL(window.handle(), true);
  ImGui_ImplOpenGL3_Init("#version 450 core");
}

Hud::~Hud() {
  ImGui_ImplOpenGL3_Shutdown();
  ImGui_ImplGlfw_Shutdown();
  ImGui::DestroyContext();
}

bool Hud::wantsMouse() const { return (visible || showHotkeys) && ImGui::GetIO().WantCaptureMouse; }
bool Hud::wantsKeyboard() const { return (visible || showHotkeys) && ImGui::GetIO().WantCaptureKeyboard; }

void Hud::draw(const HudState& state, HudActions& actions) {
  const auto now = std::chrono::steady_clock::now();
  if (mLastDraw.time_since_epoch().count() != 0) {
    const double dt = std::chrono::duration<double>(now - mLastDraw).count();
    if (dt > 0.0) mFps = mFps == 0.0 ? 1.0 / dt : 0.9 * mFps + 0.1 / dt;
  }
  mLastDraw = now;
  if (state.timings && state.timings->gpuFrame && *state.timings->gpuFrame != mLastGpuFrame) {
    mLastGpuFrame = *state.timings->gpuFrame;
    mHistory.push_back(float(state.timings->gpuTotalMs));
    while (mHistory.size() > kHistoryFrames) mHistory.pop_front();
  }
  if (!visible && !showHotkeys) return;
  ImGui_ImplOpenGL3_NewFrame();
  ImGui_ImplGlfw_NewFrame();
  ImGui::NewFrame();
  if (visible) {
    controls(state, actions);
    statistics(state);
  }
  if (showHotkeys) hotkeyList();
  ImGui::Render();
  ImGui_ImplOpenGL3_RenderDrawData(ImGui::GetDrawData());
}

void Hud::controls(const HudState& state, HudActions& actions) {
  ImGui::SetNextWindowPos(ImVec2(kMargin, kMargin), ImGuiCond_FirstUseEver);
  ImGui::SetNextWindowSize(ImVec2(kPanelWidth, 0.0f), ImGuiCond_FirstUseEver);
  ImGui::SetNextWindowSizeConstraints(ImVec2(200.0f, 0.0f), ImVec2(1e4f, ImGui::GetIO().DisplaySize.y - 2 * kMargin));
  ImGui::Begin("controls (F1 hides, H: hotkeys)", nullptr, ImGuiWindowFlags_AlwaysAutoResize);
  const Settings& s = *state.settings;
  for (const auto& [key, label] : kQuickToggles) {
    bool v = s.getBool(key);
    if (ImGui::Checkbox(label, &v)) actions.settings.emplace_back(key, v);
    if (const PropertySpec* spec = builtinProperties().find(key)) tooltip(*spec);
  }
  bool progressive = state.progressive;
  if (ImGui::Checkbox("progressive refinement", &progressive)) actions.progressive = progressive;
  if (ImGui::IsItemHovered())
    ImGui::SetTooltip("while nothing changes, each frame adds a sample: a new sub-pixel position and a new VPL set");
  ImGui::SameLine();
  ImGui::Text("%d sample%s", state.accumulated, state.accumulated == 1 ? "" : "s");
  // The buffer shown: every debug view of the render graph.
  const std::string source = s.getEnum("tonemap.source");
  if (ImGui::BeginCombo("buffer", source.c_str())) {
    for (const PassRegistry::View& v : builtinPasses().views()) {
      const bool inFrame = v.pass == "composite" ||
                           std::find(state.passes.begin(), state.passes.end(), v.pass) != state.passes.end();
      const std::string label = v.info.source + (inFrame ? "" : "  (pass not in this frame)");
      if (ImGui::Selectable(label.c_str(), v.info.source == source) && v.info.source != source)
        actions.settings.emplace_back("tonemap.source", v.info.source);
      if (ImGui::IsItemHovered()) ImGui::SetTooltip("%s", v.info.meaning.c_str());
    }
    ImGui::EndCombo();
  }
  // The animation timeline.
  if (state.animated) {
    if (ImGui::Button(state.playing ? "pause" : "play")) actions.togglePlay = true;
    ImGui::SameLine();
    const double end = state.duration > 0.0 ? state.duration : std::max(state.time, 1.0);
    double t = std::fmod(state.time, end);
    const double zero = 0.0;
    ImGui::SetNextItemWidth(150.0f);
    if (ImGui::SliderScalar("time (s)", ImGuiDataType_Double, &t, &zero, &end, "%.2f")) actions.seek = t;
    double speed = state.speed;
    const double slow = 0.0, fast = 4.0;
    ImGui::SetNextItemWidth(150.0f);
    if (ImGui::SliderScalar("speed", ImGuiDataType_Double, &speed, &slow, &fast, "%.2fx")) actions.speed = speed;
  } else {
    ImGui::TextDisabled("the scene has no animation");
  }
  settingsPanel(state, actions);
  ImGui::End();
}

void Hud::settingsPanel(const HudState& state, HudActions& actions) {
  if (!ImGui::CollapsingHeader("settings")) return;
  char filter[64];
  std::snprintf(filter, sizeof(filter), "%s", mFilter.c_str());
  if (ImGui::InputText("filter", filter, sizeof(filter))) mFilter = filter;
  const PropertyRegistry& registry = builtinProperties();
  for (const std::string& group : registry.groups()) {
    std::vector<const PropertySpec*> specs;
    for (const auto& [key, spec] : registry.all())
      if (key.compare(0, group.size() + 1, group + ".") == 0 && (mFilter.empty() || key.find(mFilter) != std::string::npos))
        specs.push_back(&spec);
    if (specs.empty()) continue;
    const bool inFrame = std::find(state.passes.begin(), state.passes.end(), group) != state.passes.end();
    const std::string title = group + (inFrame || group == "render" || group == "output" ? "" : "  (not in frame)");
    if (!mFilter.empty()) ImGui::SetNextItemOpen(true, ImGuiCond_Always);
    if (ImGui::TreeNode(group.c_str(), "%s", title.c_str())) {
      for (const PropertySpec* spec : specs) settingWidget(*spec, *state.settings, actions);
      ImGui::TreePop();
    }
  }
}

void Hud::statistics(const HudState& state) {
  const ImVec2 display = ImGui::GetIO().DisplaySize;
  ImGui::SetNextWindowPos(ImVec2(display.x - kMargin, kMargin), ImGuiCond_FirstUseEver, ImVec2(1.0f, 0.0f));
  ImGui::SetNextWindowSize(ImVec2(kPanelWidth - 40.0f, 0.0f), ImGuiCond_FirstUseEver);
  ImGui::Begin("frame", nullptr, ImGuiWindowFlags_AlwaysAutoResize);
  ImGui::Text("%.1f FPS  |  %d x %d", mFps, state.size.x, state.size.y);
  ImGui::TextWrapped("%s", state.glRenderer.c_str());
  if (state.vpls > 0)
    ImGui::Text("VPLs %d, %d bounce(s)", state.vpls, state.bounces);
  for (size_t b = 0; b < state.vplsPerBounce.size(); ++b)
    ImGui::Text("  bounce %zu: %d", b + 1, state.vplsPerBounce[b]);
  if (state.emitterVpls > 0) ImGui::Text("  emitter VPLs: %d", state.emitterVpls);
  if (state.mediaVpls > 0) ImGui::Text("  media VPLs: %d", state.mediaVpls);
  ImGui::Text("samples %d%s", state.accumulated, state.progressive ? " (progressive)" : "");
  if (state.animated) ImGui::Text("t = %.2f s%s", state.time, state.playing ? "" : " (paused)");
  const FrameTimings* t = state.timings;
  if (t && t->gpuFrame) {
    ImGui::Separator();
    ImGui::Text("GPU %.1f ms (frame %llu)", t->gpuTotalMs, static_cast<unsigned long long>(*t->gpuFrame));
    const float total = float(std::max(t->gpuTotalMs, 1e-6));
    for (const auto& [name, ms] : t->passMs) {
      char overlay[96];
      std::snprintf(overlay, sizeof(overlay), "%s  %.2f ms", name.c_str(), ms);
      ImGui::ProgressBar(float(ms) / total, ImVec2(-1.0f, 0.0f), overlay);
    }
    if (!mHistory.empty()) {
      std::vector<float> h(mHistory.begin(), mHistory.end());
      const float top = *std::max_element(h.begin(), h.end());
      ImGui::PlotLines("##history", h.data(), int(h.size()), 0, "GPU ms, last frames", 0.0f, top * 1.1f + 1e-3f,
                       ImVec2(-1.0f, 48.0f));
    }
  } else {
    ImGui::TextDisabled("GPU times: waiting for the first frame");
  }
  ImGui::End();
}

void Hud::hotkeyList() {
  const ImVec2 display = ImGui::GetIO().DisplaySize;
  ImGui::SetNextWindowPos(ImVec2(display.x * 0.5f, display.y * 0.5f), ImGuiCond_Appearing, ImVec2(0.5f, 0.5f));
  ImGui::SetNextWindowSizeConstraints(ImVec2(0.0f, 0.0f), ImVec2(display.x - 2 * kMargin, display.y - 2 * kMargin));
  ImGui::Begin("hotkeys (H closes)", &showHotkeys, ImGuiWindowFlags_AlwaysAutoResize);
  if (ImGui::BeginTable("keys", 2, ImGuiTableFlags_RowBg)) {
    for (const HudHotkey& h : hotkeys) {
      ImGui::TableNextRow();
      ImGui::TableSetColumnIndex(0);
      ImGui::TextUnformatted(h.keys.c_str());
      ImGui::TableSetColumnIndex(1);
      ImGui::TextUnformatted(h.help.c_str());
    }
    ImGui::EndTable();
  }
  ImGui::End();
}

}  // namespace ml::app
