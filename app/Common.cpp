#include "Common.h"

#include <unistd.h>

#include <algorithm>
#include <cmath>
#include <sstream>
#include <fstream>

#include "core/Error.h"
#include "image/ImageIO.h"
#include "shared/Vpl.h"

namespace ml::app {

Args::Args(int argc, char** argv, int first) {
  for (int i = first; i < argc; ++i) mArgs.emplace_back(argv[i]);
}

std::string Args::next() { return mArgs.at(mIndex++); }

std::string Args::value(const std::string& flag) {
  if (mIndex >= mArgs.size()) throw InputError("command line", "", flag + " needs a value");
  return mArgs[mIndex++];
}

int Args::intValue(const std::string& flag, int minValue, int maxValue) {
  const std::string v = value(flag);
  try {
    size_t used = 0;
    const long n = std::stol(v, &used);
    if (used != v.size() || n < minValue || n > maxValue) throw std::out_of_range("range");
    return int(n);
  } catch (const std::exception&) {
    throw InputError("command line", "",
                     flag + ": expected an integer in [" + std::to_string(minValue) + ", " +
                         std::to_string(maxValue) + "], got \"" + v + "\"");
  }
}

double Args::numberValue(const std::string& flag, double minValue, double maxValue) {
  const std::string v = value(flag);
  try {
    size_t used = 0;
    const double n = std::stod(v, &used);
    if (used != v.size() || !std::isfinite(n) || n < minValue || n > maxValue) throw std::out_of_range("range");
    return n;
  } catch (const std::exception&) {
    std::ostringstream range;
    range << "[" << minValue << ", " << maxValue << "]";
    throw InputError("command line", "", flag + ": expected a number in " + range.str() + ", got \"" + v + "\"");
  }
}

glm::ivec2 parseSize(const std::string& text, const std::string& source) {
  const size_t x = text.find('x');
  try {
    if (x == std::string::npos) throw std::invalid_argument("no x");
    size_t a = 0, b = 0;
    const int w = std::stoi(text.substr(0, x), &a);
    const int h = std::stoi(text.substr(x + 1), &b);
    if (a != x || b != text.size() - x - 1 || w < 1 || h < 1 || w > 16384 || h > 16384)
      throw std::out_of_range("range");
    return {w, h};
  } catch (const std::exception&) {
    throw InputError(source, "", "expected WxH with 1 <= W, H <= 16384, got \"" + text + "\"");
  }
}

FrameTimings medianTimings(const std::vector<FrameTimings>& frames) {
  FrameTimings out;
  if (frames.empty()) return out;
  auto median = [](std::vector<double> v) {
    std::sort(v.begin(), v.end());
    const size_t n = v.size();
    return n % 2 ? v[n / 2] : 0.5 * (v[n / 2 - 1] + v[n / 2]);
  };
  for (size_t p = 0; p < frames.front().passMs.size(); ++p) {
    std::vector<double> v;
    for (const auto& f : frames) v.push_back(f.passMs[p].second);
    out.passMs.emplace_back(frames.front().passMs[p].first, median(v));
  }
  std::vector<double> gpu, cpu;
  for (const auto& f : frames) {
    gpu.push_back(f.gpuTotalMs);
    cpu.push_back(f.cpuMs);
  }
  out.gpuTotalMs = median(gpu);
  out.cpuMs = median(cpu);
  return out;
}

nlohmann::json vplFluxJson(const Renderer& renderer) {
  nlohmann::json perBounce = nlohmann::json::array();
  if (!renderer.resources().hasBuffer("vpl_sample.vpls")) return perBounce;
  const int count = renderer.settings().getInt("vpl_sample.count");
  std::vector<gpu::VplGpu> vpls(size_t(std::max(count, 0)));
  renderer.resources().getBuffer("vpl_sample.vpls").read(0, vpls.size() * sizeof(gpu::VplGpu), vpls.data());
  std::vector<glm::dvec3> flux;
  for (const gpu::VplGpu& v : vpls) {
    const int bounce = int(v.positionBounce.w);
    if (bounce < 1 || bounce > 64) continue;  // unused slot
    if (flux.size() < size_t(bounce)) flux.resize(size_t(bounce), glm::dvec3(0.0));
    flux[size_t(bounce - 1)] += glm::dvec3(v.flux);
  }
  for (const glm::dvec3& f : flux) perBounce.push_back({f.x, f.y, f.z});
  return perBounce;
}

nlohmann::json statsJson(const Scene& scene, const Renderer& renderer, const GlContext& context,
                         const FrameTimings& timings, int timedFrames) {
  nlohmann::json passes = nlohmann::json::array();
  for (const auto& [name, ms] : timings.passMs) passes.push_back({{"name", name}, {"gpu_ms", ms}});
  const glm::ivec2 size = renderer.size();
  return {{"scene", scene.file.string()},
          {"gl", {{"renderer", context.renderer()}, {"version", context.version()},
                  {"platform", context.platformName()}}},
          {"resolution", {size.x, size.y}},
          {"timed_frames", timedFrames},
          {"statistic", "median"},
          {"passes", passes},
          {"gpu_total_ms", timings.gpuTotalMs},
          {"cpu_frame_ms", timings.cpuMs},
          {"triangles", scene.triangleCount()},
          {"lights", scene.lights.size()},
          {"vpl_flux", vplFluxJson(renderer)},
          {"settings", renderer.settings().toJson()}};
}

void requireFinite(const LayeredImage& image, const std::string& what) {
  for (const auto& layer : image.layers) {
    const size_t bad = countNonFinite(layer);
    if (bad) throw RuntimeError(what + ": layer \"" + layer.name + "\" has " + std::to_string(bad) + " NaN/Inf values");
  }
}

void writeJsonFile(const std::filesystem::path& file, const nlohmann::json& value) {
  if (file.has_parent_path()) std::filesystem::create_directories(file.parent_path());
  const std::filesystem::path tmp = file.string() + ".tmp";
  {
    std::ofstream out(tmp);
    if (!out) throw RuntimeError("cannot write " + file.string());
    out << value.dump(2) << "\n";
    if (!out) throw RuntimeError("cannot write " + file.string());
  }
  std::filesystem::rename(tmp, file);
}

void writeImageOutput(const std::filesystem::path& file, const Renderer& renderer,
                      const std::vector<std::string>& layers) {
  const std::string ext = file.extension().string();
  if (ext == ".exr") {
    const LayeredImage image = renderer.readLayers(layers.empty() ? Renderer::layerNames() : layers);
    requireFinite(image, file.string());
    const bool asFloat = renderer.settings().getEnum("output.exr_pixel_type") == "float";
    writeExr(file, image, asFloat ? ExrPixelType::Float : ExrPixelType::Half);
  } else if (ext == ".png") {
    writePng(file, renderer.readDisplay());
  } else {
    throw InputError(file.string(), "", "unknown output type (expected .exr or .png)");
  }
}

bool stderrIsTerminal() { return isatty(STDERR_FILENO) != 0; }

}  // namespace ml::app
