#include "CaptureScript.h"

#include <cmath>
#include <cstdio>
#include <set>

#include "core/Error.h"
#include "core/JsonReader.h"
#include "render/Renderer.h"

namespace ml::app {

namespace {
constexpr int kMaxTimedFrames = 10000;
constexpr size_t kMaxJobs = 100000;  // a sweep larger than this is a typo, not an experiment

const std::vector<std::string> kOutputKinds = {"exr", "png", "stats"};

std::vector<std::string> readStringList(const JsonReader& r, const std::vector<std::string>& allowed,
                                        const char* what) {
  std::vector<std::string> out;
  for (size_t i = 0; i < r.size(); ++i) {
    const JsonReader e = r.at(i);
    const std::string v = e.asString();
    if (!allowed.empty() && std::find(allowed.begin(), allowed.end(), v) == allowed.end()) {
      std::string list;
      for (const auto& a : allowed) list += (list.empty() ? "" : ", ") + a;
      e.fail(std::string("unknown ") + what + " \"" + v + "\" (expected one of: " + list + ")");
    }
    out.push_back(v);
  }
  return out;
}

std::string valueTag(const nlohmann::json& v) {
  if (v.is_string()) {
    std::string s = v.get<std::string>();
    for (char& c : s)
      if (!std::isalnum(static_cast<unsigned char>(c)) && c != '-' && c != '.') c = '_';
    return s;
  }
  if (v.is_array()) {
    std::string s;
    for (const auto& e : v) s += (s.empty() ? "" : "x") + valueTag(e);
    return s;
  }
  return v.dump();
}
}  // namespace

Camera CameraOverride::applyTo(Camera c) const {
  if (position) c.position = *position;
  if (target) c.target = *target;
  if (up) c.up = *up;
  if (fovYDeg) c.fovYDeg = *fovYDeg;
  return c;
}

CaptureScript loadCaptureScript(const std::filesystem::path& file, const PropertyRegistry& registry) {
  const Json root = readJsonFile(file);
  const std::string f = file.string();
  JsonReader r(root, f);
  r.allowOnlyKeys({"version", "scene", "settings", "time_step", "timing", "outputs", "layers", "frames", "sweep",
                   "sequence"});
  if (auto v = r.find("version")) {
    if (v->asInt(1, 1000) != 1) v->fail("unsupported capture version (expected 1)");
  }
  CaptureScript s;
  s.file = file;
  const JsonReader sceneField = r.at("scene");
  s.scene = file.parent_path() / sceneField.asString();
  if (!std::filesystem::exists(s.scene)) sceneField.fail("scene file not found: " + s.scene.string());

  Settings check(registry);
  if (auto v = r.find("settings")) {
    check.setFromJson(v->json(), f, "/settings");
    s.settings = v->json();
  }
  if (auto v = r.find("time_step")) s.timeStep = v->asNumber(0.0, 3600.0);
  if (auto v = r.find("timing")) {
    v->allowOnlyKeys({"warmup", "frames"});
    if (auto w = v->find("warmup")) s.warmupFrames = w->asInt(0, kMaxTimedFrames);
    if (auto n = v->find("frames")) s.timedFrames = n->asInt(1, kMaxTimedFrames);
  }
  std::vector<std::string> defaultOutputs = {"exr", "png"};
  if (auto v = r.find("outputs")) defaultOutputs = readStringList(*v, kOutputKinds, "output");
  std::vector<std::string> defaultLayers;
  if (auto v = r.find("layers")) defaultLayers = readStringList(*v, Renderer::layerNames(), "layer");

  if (auto sq = r.find("sequence")) {
    if (r.has("frames")) r.at("frames").fail("give \"frames\" or \"sequence\", not both");
    sq->allowOnlyKeys({"from", "to", "fps", "name", "mp4"});
    CaptureSequence seq;
    seq.from = sq->at("from").asNumber(-1e9, 1e9);
    const JsonReader to = sq->at("to");
    seq.to = to.asNumber(-1e9, 1e9);
    if (!(seq.to > seq.from)) to.fail("a sequence needs to > from");
    seq.fps = sq->at("fps").asNumber(1e-3, 1000.0);
    seq.name = sq->string("name", "frame");
    if (seq.name.empty() || seq.name.find('/') != std::string::npos || seq.name[0] == '.')
      sq->at("name").fail("a sequence name must be a plain file name");
    seq.mp4 = sq->boolean("mp4", true);
    const double count = std::round((seq.to - seq.from) * seq.fps);
    if (count < 1.0 || count > double(kMaxJobs))
      sq->fail("the sequence has " + std::to_string(int64_t(count)) + " frames (it may have 1 to " +
               std::to_string(kMaxJobs) + ")");
    if (seq.mp4 && std::find(defaultOutputs.begin(), defaultOutputs.end(), "png") == defaultOutputs.end())
      defaultOutputs.push_back("png");  // the video is made from the PNGs
    for (int i = 0; i < int(count); ++i) {
      CaptureFrame frame;
      char name[32];
      std::snprintf(name, sizeof(name), "_%04d", i);
      frame.name = seq.name + name;
      frame.time = seq.from + double(i) / seq.fps;
      frame.outputs = defaultOutputs;
      frame.layers = defaultLayers;
      s.frames.push_back(std::move(frame));
    }
    s.sequence = seq;
  }

  static const Json kNoFrames = Json::array();
  const JsonReader frames = s.sequence ? JsonReader(kNoFrames, f, "/frames") : r.at("frames");
  if (frames.size() == 0 && !s.sequence) frames.fail("a capture needs at least one frame");
  std::set<std::string> names;
  for (size_t i = 0; i < frames.size(); ++i) {
    const JsonReader fr = frames.at(i);
    fr.allowOnlyKeys({"name", "camera", "time", "settings", "outputs", "layers"});
    CaptureFrame frame;
    frame.name = fr.string("name", "frame" + std::to_string(i));
    if (frame.name.empty() || frame.name.find('/') != std::string::npos || frame.name[0] == '.')
      fr.at("name").fail("a frame name must be a plain file name");
    // A default name ("frame<i>") can collide with an explicit one; then the frame itself is at fault.
    if (!names.insert(frame.name).second)
      (fr.has("name") ? fr.at("name") : fr).fail("duplicate frame name \"" + frame.name + "\"");
    if (auto c = fr.find("camera")) {
      c->allowOnlyKeys({"position", "target", "up", "fov_y_deg"});
      if (auto v = c->find("position")) frame.camera.position = v->asVec3();
      if (auto v = c->find("target")) frame.camera.target = v->asVec3();
      if (auto v = c->find("up")) frame.camera.up = v->asVec3();
      if (auto v = c->find("fov_y_deg")) frame.camera.fovYDeg = float(v->asNumber(1e-3, 179.0));
    }
    if (auto v = fr.find("time")) frame.time = v->asNumber(-1e9, 1e9);
    if (auto v = fr.find("settings")) {
      frame.settingsPath = v->path();
      check.setFromJson(v->json(), f, v->path());
      frame.settings = v->json();
    }
    frame.outputs = defaultOutputs;
    if (auto v = fr.find("outputs")) frame.outputs = readStringList(*v, kOutputKinds, "output");
    frame.layers = defaultLayers;
    if (auto v = fr.find("layers")) frame.layers = readStringList(*v, Renderer::layerNames(), "layer");
    s.frames.push_back(std::move(frame));
  }

  if (auto sw = r.find("sweep")) {
    sw->requireObject();
    size_t jobs = s.frames.size();
    for (const std::string& key : sw->keys()) {
      const JsonReader values = sw->at(key);
      if (values.size() == 0) values.fail("a sweep needs at least one value");
      SweepAxis axis;
      axis.key = key;
      for (size_t i = 0; i < values.size(); ++i) {
        check.set(key, values.at(i).json(), f, values.at(i).path());
        axis.values.push_back(values.at(i).json());
      }
      jobs *= axis.values.size();
      if (jobs > kMaxJobs) values.fail("the sweep expands to more than " + std::to_string(kMaxJobs) + " frames");
      s.sweep.push_back(std::move(axis));
    }
  }
  return s;
}

std::vector<CaptureJob> expandCapture(const CaptureScript& script) {
  size_t combinations = 1;
  for (const auto& a : script.sweep) combinations *= a.values.size();
  std::vector<CaptureJob> jobs;
  for (size_t fi = 0; fi < script.frames.size(); ++fi) {
    for (size_t c = 0; c < combinations; ++c) {
      CaptureJob job;
      job.frameIndex = fi;
      job.frame = &script.frames[fi];
      job.outputStem = job.frame->name;
      size_t rest = c;
      for (const auto& a : script.sweep) {
        const auto& v = a.values[rest % a.values.size()];
        rest /= a.values.size();
        job.sweepValues.emplace_back(a.key, v);
        job.outputStem += "__" + a.key + "=" + valueTag(v);
      }
      jobs.push_back(std::move(job));
    }
  }
  return jobs;
}

}  // namespace ml::app
