#include <cmath>
#include <sstream>

#include "Commands.h"
#include "Common.h"
#include "core/Error.h"
#include "core/Log.h"
#include "render/BuiltinPasses.h"
#include "render/BuiltinProperties.h"
#include "render/RenderGraph.h"
#include "scene/SceneLoader.h"
#include "scene/ScenePose.h"

namespace ml::app {

namespace {
std::vector<std::string> splitList(const std::string& text) {
  std::vector<std::string> out;
  std::stringstream s(text);
  for (std::string item; std::getline(s, item, ',');)
    if (!item.empty()) out.push_back(item);
  return out;
}
}  // namespace

int renderCommand(int argc, char** argv) {
  Args args(argc, argv, 2);
  std::string scenePath;
  std::vector<std::filesystem::path> outputs;
  std::optional<std::filesystem::path> statsPath;
  std::vector<std::string> layers;
  Settings overrides(builtinProperties());
  GlContextOptions glOptions;
  int timedFrames = 1;
  double time = 0.0;
  int accumulate = 0;
  while (!args.done()) {
    const std::string a = args.next();
    if (a == "-o" || a == "--output") outputs.emplace_back(args.value(a));
    else if (a == "--size") {
      const glm::ivec2 s = parseSize(args.value(a), "--size");
      overrides.set("render.size", nlohmann::json::array({s.x, s.y}), "--size");
    } else if (a == "--set") overrides.setFromString(args.value(a));
    else if (a == "--stats") statsPath = args.value(a);
    else if (a == "--layers") layers = splitList(args.value(a));
    else if (a == "--frames") timedFrames = args.intValue(a, 1, 100000);
    else if (a == "--time") time = args.numberValue(a, -1e9, 1e9);
    else if (a == "--accumulate") accumulate = args.intValue(a, 1, 65536);
    else if (a == "--gl") glOptions.backend = parseGlBackend(args.value(a));
    else if (a == "--quiet") setLogLevel(LogLevel::Warning);
    else if (!a.empty() && a[0] == '-') throw InputError("command line", "", "unknown option " + a);
    else if (scenePath.empty()) scenePath = a;
    else throw InputError("command line", "", "unexpected argument \"" + a + "\"");
  }
  if (scenePath.empty()) throw InputError("command line", "", "render needs a SCENE.json");
  if (outputs.empty()) throw InputError("command line", "", "render needs -o OUT.exr or -o OUT.png");
  for (const auto& o : outputs) {
    const std::string ext = o.extension().string();
    if (ext != ".exr" && ext != ".png")
      throw InputError(o.string(), "", "unknown output type (expected .exr or .png)");
  }
  for (const auto& l : layers) {
    const auto& known = Renderer::layerNames();
    if (std::find(known.begin(), known.end(), l) == known.end())
      throw InputError("--layers", "", "unknown layer \"" + l + "\"");
  }

  const Scene scene = loadScene(scenePath, builtinProperties());
  Settings settings = scene.render;
  settings.merge(overrides);

  auto context = createHeadlessContext(glOptions);
  Renderer renderer(scene, settings);
  std::vector<FrameTimings> frames;
  if (accumulate > 0) {
    // Progressive refinement, as the viewer does while nothing moves: N frames, each one more sample.
    if (timedFrames > 1) throw InputError("command line", "", "--accumulate and --frames cannot be combined");
    renderer.setProgressive(true);
    for (int i = 0; i < accumulate; ++i) {
      renderer.render(cameraAt(scene, time), unsigned(i), time);
      frames.push_back(renderer.waitForTimings());
    }
  } else {
    // One warm-up frame when timing several (shader compilation and first-touch allocations happen there).
    const int total = timedFrames > 1 ? timedFrames + 1 : 1;
    for (int i = 0; i < total; ++i) {
      renderer.render(cameraAt(scene, time), 0, time);
      const FrameTimings t = renderer.waitForTimings();
      if (total == 1 || i > 0) frames.push_back(t);
    }
  }
  const FrameTimings timing = medianTimings(frames);
  for (const auto& o : outputs) {
    writeImageOutput(o, renderer, layers);
    logInfo("wrote ", o.string());
  }
  if (statsPath) {
    writeJsonFile(*statsPath, statsJson(scene, renderer, *context, timing, int(frames.size())));
    logInfo("wrote ", statsPath->string());
  }
  return kExitOk;
}

namespace {
const char* kTypeNames[] = {"bool", "int", "float", "enum", "int2"};

nlohmann::json limitJson(double v) {
  if (std::isinf(v)) return v > 0 ? "inf" : "-inf";
  return v;
}
}  // namespace

int settingsCommand(int argc, char** argv) {
  Args args(argc, argv, 2);
  bool json = false;
  while (!args.done()) {
    const std::string a = args.next();
    if (a == "--json") json = true;
    else throw InputError("command line", "", "unknown option " + a + " (settings takes --json)");
  }
  if (json) {
    nlohmann::json out = nlohmann::json::array();
    for (const auto& [key, spec] : builtinProperties().all()) {
      nlohmann::json j = {{"key", key}, {"type", kTypeNames[int(spec.type)]}, {"default", spec.defaultValue},
                          {"unit", spec.unit}, {"help", spec.help}};
      if (spec.type == PropertyType::Int || spec.type == PropertyType::Float || spec.type == PropertyType::Int2) {
        j["min"] = limitJson(spec.minValue);
        j["max"] = limitJson(spec.maxValue);
      }
      if (spec.type == PropertyType::Enum || !spec.choices.empty()) j["choices"] = spec.choices;
      out.push_back(j);
    }
    std::printf("%s\n", out.dump(2).c_str());
    return kExitOk;
  }
  for (const auto& [key, spec] : builtinProperties().all()) {
    std::string range;
    if (spec.type == PropertyType::Int || spec.type == PropertyType::Float || spec.type == PropertyType::Int2) {
      std::ostringstream r;
      if (spec.type == PropertyType::Float) r << "[" << spec.minValue << ", " << spec.maxValue << "]";
      else r << "[" << (long long)spec.minValue << ", " << (long long)spec.maxValue << "]";
      range = r.str();
    } else if (spec.type == PropertyType::Enum) {
      for (const auto& c : spec.choices) range += (range.empty() ? "" : " | ") + c;
    }
    std::printf("%-32s %-5s default %-18s %-28s %-7s %s\n", key.c_str(), kTypeNames[int(spec.type)],
                spec.defaultValue.dump().c_str(), range.c_str(), spec.unit.c_str(), spec.help.c_str());
  }
  return kExitOk;
}

int passesCommand(int argc, char** argv) {
  Args args(argc, argv, 2);
  std::string scenePath;
  Settings overrides(builtinProperties());
  bool json = false;
  while (!args.done()) {
    const std::string a = args.next();
    if (a == "--json") json = true;
    else if (a == "--set") overrides.setFromString(args.value(a));
    else if (a == "--size") {
      const glm::ivec2 s = parseSize(args.value(a), "--size");
      overrides.set("render.size", nlohmann::json::array({s.x, s.y}), "--size");
    } else if (!a.empty() && a[0] == '-') throw InputError("command line", "", "unknown option " + a);
    else if (scenePath.empty()) scenePath = a;
    else throw InputError("command line", "", "unexpected argument \"" + a + "\"");
  }
  if (scenePath.empty()) throw InputError("command line", "", "passes needs a SCENE.json");
  const Scene scene = loadScene(scenePath, builtinProperties());
  Settings settings = scene.render;
  settings.merge(overrides);
  const FrameGraph graph = buildFrameGraph(builtinPasses(), scene, settings);
  if (json) std::printf("%s\n", frameGraphJson(builtinPasses(), graph, scenePath).dump(2).c_str());
  else std::printf("%s", frameGraphText(builtinPasses(), graph).c_str());
  return kExitOk;
}

}  // namespace ml::app
