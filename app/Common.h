#pragma once
// Shared by the subcommands: the effective settings, output writing, stats JSON, command-line helpers.
#include <filesystem>
#include <optional>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "core/Properties.h"
#include "image/Image.h"
#include "platform/GlContext.h"
#include "render/Renderer.h"
#include "scene/Scene.h"

namespace ml::app {

// Minimal argument cursor: flags and values in order, with errors naming the flag.
class Args {
 public:
  Args(int argc, char** argv, int first);
  bool done() const { return mIndex >= mArgs.size(); }
  std::string next();                      // the next token
  std::string value(const std::string& flag);  // the value after a flag; InputError if missing
  int intValue(const std::string& flag, int minValue, int maxValue);
  double numberValue(const std::string& flag, double minValue, double maxValue);  // a finite number in range

 private:
  std::vector<std::string> mArgs;
  size_t mIndex = 0;
};

glm::ivec2 parseSize(const std::string& text, const std::string& source);

struct HeadlessOptions {
  GlBackend backend = GlBackend::Auto;
};

// Median of per-frame timings (GPU per pass, GPU total, CPU).
FrameTimings medianTimings(const std::vector<FrameTimings>& frames);

// The flux (W, RGB) the surface VPLs of each bounce carry, read back from vpl_sample.vpls: [[r, g, b] of bounce 1,
// ...]; empty when the frame made no VPLs.
nlohmann::json vplFluxJson(const Renderer& renderer);
nlohmann::json statsJson(const Scene& scene, const Renderer& renderer, const GlContext& context,
                         const FrameTimings& timings, int timedFrames);

// Writes an output by extension: .exr (the given layers, or all), .png (display image), .json (stats).
void writeImageOutput(const std::filesystem::path& file, const Renderer& renderer,
                      const std::vector<std::string>& layers);
void writeJsonFile(const std::filesystem::path& file, const nlohmann::json& value);

// Refuses to go on if any layer has NaN or Inf (the writers refuse too; this names the layer).
void requireFinite(const LayeredImage& image, const std::string& what);

bool stderrIsTerminal();

}  // namespace ml::app
