#pragma once
// Capture scripts (JSON): a scene, settings, frames (camera/time/settings/outputs per frame) and sweeps
// (the cross product of setting values). Parsed and validated completely before anything is rendered.
#include <filesystem>
#include <optional>
#include <string>
#include <vector>

#include "core/Properties.h"
#include "scene/Scene.h"

namespace ml::app {

struct CameraOverride {
  std::optional<glm::vec3> position, target, up;
  std::optional<float> fovYDeg;
  Camera applyTo(Camera c) const;
};

struct CaptureFrame {
  std::string name;
  CameraOverride camera;
  std::optional<double> time;  // seconds; default frame index * time_step
  nlohmann::json settings = nlohmann::json::object();
  std::string settingsPath;  // JSON pointer of settings, for errors
  std::vector<std::string> outputs;  // "exr", "png", "stats"
  std::vector<std::string> layers;   // EXR layers; empty: all
};

struct SweepAxis {
  std::string key;
  std::vector<nlohmann::json> values;
};

// "sequence": frames at from + i / fps for i = 0 .. round((to - from) fps) - 1 (to itself excluded, so a looping
// animation's sequence does not repeat its first frame), named <name>_0000, ...; an MP4 (H.264, yuv420p) of
// their PNGs through ffmpeg unless "mp4" is false.
struct CaptureSequence {
  double from = 0.0, to = 0.0, fps = 30.0;
  std::string name = "frame";
  bool mp4 = true;
};

struct CaptureScript {
  std::filesystem::path file;
  std::filesystem::path scene;  // resolved against the capture file's folder
  nlohmann::json settings = nlohmann::json::object();
  double timeStep = 1.0 / 60.0;  // s
  int warmupFrames = 0;
  int timedFrames = 1;
  std::vector<CaptureFrame> frames;
  std::vector<SweepAxis> sweep;  // cross product; empty: one combination
  std::optional<CaptureSequence> sequence;  // its frames are in `frames`
};

CaptureScript loadCaptureScript(const std::filesystem::path& file, const PropertyRegistry& registry);

// One rendered frame of the expanded script.
struct CaptureJob {
  size_t frameIndex = 0;
  const CaptureFrame* frame = nullptr;
  std::vector<std::pair<std::string, nlohmann::json>> sweepValues;
  std::string outputStem;  // "<frame>" or "<frame>__<key>=<value>__..."
};
std::vector<CaptureJob> expandCapture(const CaptureScript& script);

}  // namespace ml::app

namespace ml {
class GlContext;
}
namespace ml::app {
// Renders every job of a validated script into outDir (outputs, capture.json, timings.csv); returns the summary.
// ffmpeg: numbered PNGs (a printf pattern) -> H.264 MP4 (yuv420p); RuntimeError when ffmpeg fails.
void writeSequenceVideo(const std::filesystem::path& pattern, double fps, const std::filesystem::path& video);
nlohmann::json runCapture(const CaptureScript& script, const Scene& scene, GlContext& context,
                          const std::filesystem::path& outDir, const Settings& commandLine);

}  // namespace ml::app
