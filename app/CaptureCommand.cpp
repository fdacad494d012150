#include <algorithm>
#include <cstdio>
#include <cstdlib>
#include <fstream>

#include "CaptureScript.h"
#include "Commands.h"
#include "Common.h"
#include "core/Error.h"
#include "core/Log.h"
#include "render/BuiltinProperties.h"
#include "scene/SceneLoader.h"
#include "scene/ScenePose.h"

namespace ml::app {

namespace {
Settings jobSettings(const Scene& scene, const CaptureScript& script, const CaptureJob& job,
                     const Settings& commandLine) {
  Settings s = scene.render;
  s.setFromJson(script.settings, script.file.string(), "/settings");
  s.setFromJson(job.frame->settings, script.file.string(), job.frame->settingsPath);
  for (const auto& [key, value] : job.sweepValues) s.set(key, value, script.file.string(), "/sweep/" + key);
  s.merge(commandLine);
  return s;
}
std::string shellQuote(const std::string& text) {
  std::string out = "'";
  for (char c : text) out += c == '\'' ? std::string("'\\''") : std::string(1, c);
  return out + "'";
}
}  // namespace

// H.264 in yuv420p (what players and browsers take) from numbered PNGs, padded to even sizes (4:2:0 needs them).
void writeSequenceVideo(const std::filesystem::path& pattern, double fps, const std::filesystem::path& video) {
  const std::filesystem::path partial = video.string() + ".partial.mp4";
  char rate[32];
  std::snprintf(rate, sizeof(rate), "%.6g", fps);
  const std::string command = "ffmpeg -hide_banner -loglevel error -y -framerate " + std::string(rate) + " -i " +
                              shellQuote(pattern.string()) +
                              " -vf 'pad=ceil(iw/2)*2:ceil(ih/2)*2' -c:v libx264 -pix_fmt yuv420p -crf 18 " +
                              shellQuote(partial.string());
  const int rc = std::system(command.c_str());
  if (rc != 0) {
    std::filesystem::remove(partial);
    throw RuntimeError("ffmpeg failed (exit " + std::to_string(rc) + ") making " + video.string() +
                       " from " + pattern.string() + "; is ffmpeg installed (Debian: ffmpeg)?");
  }
  std::filesystem::rename(partial, video);
}

namespace {
std::string csvField(const std::string& text) {
  if (text.find_first_of(",\"") == std::string::npos) return text;
  std::string out = "\"";
  for (char c : text) out += c == '"' ? std::string("\"\"") : std::string(1, c);
  return out + "\"";
}
}  // namespace

nlohmann::json runCapture(const CaptureScript& script, const Scene& scene, GlContext& context,
                          const std::filesystem::path& outDir, const Settings& commandLine) {
  const std::vector<CaptureJob> jobs = expandCapture(script);
  std::vector<Settings> settings;
  for (const auto& job : jobs) settings.push_back(jobSettings(scene, script, job, commandLine));
  Renderer renderer(scene, settings.front());
  std::filesystem::create_directories(outDir);
  nlohmann::json summary = {{"capture", script.file.string()},
                            {"scene", script.scene.string()},
                            {"gl", {{"renderer", context.renderer()}, {"platform", context.platformName()}}},
                            {"timing", {{"warmup", script.warmupFrames}, {"frames", script.timedFrames},
                                        {"statistic", "median"}}},
                            {"frames", nlohmann::json::array()}};
  const bool terminal = stderrIsTerminal();
  std::vector<std::string> passOrder;
  for (size_t j = 0; j < jobs.size(); ++j) {
    const CaptureJob& job = jobs[j];
    renderer.setSettings(settings[j]);
    const unsigned frameIndex = unsigned(job.frameIndex);
    const double time = job.frame->time.value_or(double(job.frameIndex) * script.timeStep);
    // An animated camera at the frame's time, then the frame's own camera keys.
    const Camera camera = job.frame->camera.applyTo(cameraAt(scene, time));
    for (int w = 0; w < script.warmupFrames; ++w) renderer.render(camera, frameIndex, time);
    std::vector<FrameTimings> timings;
    for (int t = 0; t < script.timedFrames; ++t) {
      renderer.render(camera, frameIndex, time);
      timings.push_back(renderer.waitForTimings());  // this frame's GPU times (read back later by the viewer)
    }
    const FrameTimings median = medianTimings(timings);

    nlohmann::json entry = {{"name", job.outputStem}, {"frame", job.frame->name}, {"frame_index", frameIndex},
                            {"time", time}, {"sweep", nlohmann::json::object()}, {"files", nlohmann::json::object()}};
    for (const auto& [k, v] : job.sweepValues) entry["sweep"][k] = v;
    for (const std::string& kind : job.frame->outputs) {
      const std::filesystem::path file = outDir / (job.outputStem + "." + (kind == "stats" ? "stats.json" : kind));
      if (kind == "stats") writeJsonFile(file, statsJson(scene, renderer, context, median, script.timedFrames));
      else writeImageOutput(file, renderer, job.frame->layers);
      entry["files"][kind] = file.filename().string();
    }
    nlohmann::json passes = nlohmann::json::object();
    for (const auto& [name, ms] : median.passMs) passes[name] = ms;
    entry["gpu_ms"] = passes;
    entry["gpu_total_ms"] = median.gpuTotalMs;
    entry["cpu_frame_ms"] = median.cpuMs;
    entry["vpl_flux"] = vplFluxJson(renderer);
    summary["frames"].push_back(entry);
    for (const std::string& p : renderer.passNames())  // frames may run different passes (settings sweeps)
      if (std::find(passOrder.begin(), passOrder.end(), p) == passOrder.end()) passOrder.push_back(p);
    if (getenv("MANYLIGHTS_NO_PROGRESS") == nullptr && logLevel() <= LogLevel::Info) {
      std::fprintf(stderr, "%s[%zu/%zu] %s  gpu %.2f ms%s", terminal ? "\r\033[K" : "", j + 1, jobs.size(),
                   job.outputStem.c_str(), median.gpuTotalMs, terminal && j + 1 < jobs.size() ? "" : "\n");
      std::fflush(stderr);
    }
  }
  writeJsonFile(outDir / "capture.json", summary);
  // A flat table of the per-pass medians for spreadsheets and plots.
  {
    const std::filesystem::path csv = outDir / "timings.csv";
    std::ofstream out(csv.string() + ".tmp");
    // Every pass any frame ran, in the order they first ran; 0 where a frame did not run it.
    const std::vector<std::string>& passNames = passOrder;
    out << "name,frame,time";
    for (const auto& a : script.sweep) out << "," << a.key;
    for (const auto& p : passNames) out << ",gpu_ms." << p;
    out << ",gpu_total_ms,cpu_frame_ms\n";
    for (const auto& e : summary["frames"]) {
      out << e["name"].get<std::string>() << "," << e["frame"].get<std::string>() << "," << e["time"].get<double>();
      for (const auto& a : script.sweep) out << "," << csvField(e["sweep"][a.key].dump());
      for (const auto& p : passNames) out << "," << (e["gpu_ms"].contains(p) ? e["gpu_ms"][p].get<double>() : 0.0);
      out << "," << e["gpu_total_ms"].get<double>() << "," << e["cpu_frame_ms"].get<double>() << "\n";
    }
    out.close();
    std::filesystem::rename(csv.string() + ".tmp", csv);
  }
  if (script.sequence && script.sequence->mp4) {
    const std::filesystem::path video = outDir / (script.sequence->name + ".mp4");
    writeSequenceVideo(outDir / (script.sequence->name + "_%04d.png"), script.sequence->fps, video);
    summary["video"] = video.filename().string();
    writeJsonFile(outDir / "capture.json", summary);
  }
  return summary;
}

int captureCommand(int argc, char** argv) {
  Args args(argc, argv, 2);
  std::string capturePath;
  std::filesystem::path outDir;
  GlContextOptions glOptions;
  Settings commandLine(builtinProperties());
  while (!args.done()) {
    const std::string a = args.next();
    if (a == "-o" || a == "--output") outDir = args.value(a);
    else if (a == "--gl") glOptions.backend = parseGlBackend(args.value(a));
    else if (a == "--set") commandLine.setFromString(args.value(a));
    else if (a == "--quiet") setLogLevel(LogLevel::Warning);
    else if (!a.empty() && a[0] == '-') throw InputError("command line", "", "unknown option " + a);
    else if (capturePath.empty()) capturePath = a;
    else throw InputError("command line", "", "unexpected argument \"" + a + "\"");
  }
  if (capturePath.empty()) throw InputError("command line", "", "capture needs a CAPTURE.json");
  if (outDir.empty()) throw InputError("command line", "", "capture needs -o DIR");

  // Validate everything before rendering or writing anything.
  const CaptureScript script = loadCaptureScript(capturePath, builtinProperties());
  const Scene scene = loadScene(script.scene, builtinProperties());
  const size_t jobCount = expandCapture(script).size();
  for (const auto& job : expandCapture(script)) jobSettings(scene, script, job, commandLine);

  if (script.sequence && script.sequence->mp4 && std::system("command -v ffmpeg > /dev/null 2>&1") != 0)
    throw RuntimeError(script.file.string() + ": /sequence/mp4: making the MP4 needs ffmpeg on PATH (Debian: ffmpeg); "
                       "install it or set \"mp4\": false");
  auto context = createHeadlessContext(glOptions);
  runCapture(script, scene, *context, outDir, commandLine);
  logInfo("wrote ", jobCount, " frame(s) to ", outDir.string());
  return kExitOk;
}

}  // namespace ml::app
