// Golden-image checks: render each test's capture, compare its EXR layers with the stored references under the
// test's metric and tolerance, and on failure leave the image, the reference and a difference picture.
#include <cmath>
#include <cstdio>

#include "CaptureScript.h"
#include "Commands.h"
#include "Common.h"
#include "core/Error.h"
#include "core/JsonReader.h"
#include "core/Log.h"
#include "image/ImageIO.h"
#include "image/Metrics.h"
#include "render/BuiltinProperties.h"
#include "scene/SceneLoader.h"

namespace ml::app {

namespace {
struct GoldenTest {
  std::string name;
  std::filesystem::path capture;
  std::vector<std::string> layers;
  std::string metric;
  double tolerance = 0.0;
  double differenceScale = 0.05;  // |test - reference| (radiance) shown as full red in the difference picture
  std::filesystem::path requiredPath;  // a file or folder outside the repository the test needs (shared assets)
};

std::vector<GoldenTest> loadSuite(const std::filesystem::path& file) {
  const Json root = readJsonFile(file);
  JsonReader r(root, file.string());
  r.allowOnlyKeys({"tests", "description"});
  const JsonReader tests = r.at("tests");
  std::vector<GoldenTest> out;
  for (size_t i = 0; i < tests.size(); ++i) {
    const JsonReader t = tests.at(i);
    t.allowOnlyKeys({"name", "capture", "layers", "metric", "tolerance", "difference_scale", "requires", "why"});
    GoldenTest g;
    g.name = t.at("name").asString();
    g.capture = file.parent_path() / t.at("capture").asString();
    const JsonReader layers = t.at("layers");
    for (size_t k = 0; k < layers.size(); ++k) {
      const std::string l = layers.at(k).asString();
      const auto& known = Renderer::layerNames();
      if (std::find(known.begin(), known.end(), l) == known.end()) layers.at(k).fail("unknown layer \"" + l + "\"");
      g.layers.push_back(l);
    }
    g.metric = t.at("metric").asEnum({"rmse", "relmse", "maxabs"});
    g.tolerance = t.at("tolerance").asNumber(0.0, 1e9);
    if (auto d = t.find("difference_scale")) g.differenceScale = d->asPositive();
    if (auto q = t.find("requires")) g.requiredPath = file.parent_path() / q->asString();
    out.push_back(std::move(g));
  }
  return out;
}
}  // namespace

int goldenCommand(int argc, char** argv) {
  Args args(argc, argv, 2);
  std::filesystem::path suitePath, outDir = "golden-out";
  std::string only;
  bool update = false;
  GlContextOptions glOptions;
  while (!args.done()) {
    const std::string a = args.next();
    if (a == "--update") update = true;
    else if (a == "--out") outDir = args.value(a);
    else if (a == "--only") only = args.value(a);
    else if (a == "--gl") glOptions.backend = parseGlBackend(args.value(a));
    else if (!a.empty() && a[0] == '-') throw InputError("command line", "", "unknown option " + a);
    else if (suitePath.empty()) suitePath = a;
    else throw InputError("command line", "", "unexpected argument \"" + a + "\"");
  }
  if (suitePath.empty()) throw InputError("command line", "", "golden needs a SUITE.json");
  const std::vector<GoldenTest> tests = loadSuite(suitePath);
  const std::filesystem::path referenceRoot = suitePath.parent_path() / "references";

  auto context = createHeadlessContext(glOptions);
  Settings none(builtinProperties());
  int failures = 0, ran = 0;
  for (const GoldenTest& test : tests) {
    if (!only.empty() && test.name != only) continue;
    ++ran;
    if (!test.requiredPath.empty() && !std::filesystem::exists(test.requiredPath)) {
      std::printf("skip  %s: %s is not there\n", test.name.c_str(), test.requiredPath.string().c_str());
      continue;
    }
    const CaptureScript script = loadCaptureScript(test.capture, builtinProperties());
    const Scene scene = loadScene(script.scene, builtinProperties());
    const std::filesystem::path renderDir = outDir / test.name;
    const nlohmann::json summary = runCapture(script, scene, *context, renderDir, none);
    for (const auto& frame : summary["frames"]) {
      const std::string stem = frame["name"].get<std::string>();
      if (!frame["files"].contains("exr")) {
        logError("golden ", test.name, "/", stem, ": the capture writes no EXR");
        ++failures;
        continue;
      }
      const std::filesystem::path rendered = renderDir / frame["files"]["exr"].get<std::string>();
      const LayeredImage image = readExr(rendered);
      const std::filesystem::path reference = referenceRoot / test.name / (stem + ".exr");
      size_t nonFinite = countNonFinite(image);
      if (update) {
        LayeredImage kept;
        for (const auto& l : test.layers) {
          const ImageLayer* layer = image.find(l);
          if (!layer) throw RuntimeError("golden " + test.name + ": rendered image has no layer " + l);
          kept.add(*layer);
        }
        writeExr(reference, kept, ExrPixelType::Float);
        std::printf("updated %s\n", reference.string().c_str());
        continue;
      }
      if (!std::filesystem::exists(reference)) {
        logError("golden ", test.name, "/", stem, ": no reference ", reference.string(),
                 " (run scripts/update_golden.sh)");
        ++failures;
        continue;
      }
      const LayeredImage ref = readExr(reference);
      bool ok = nonFinite == 0;
      if (nonFinite) logError("golden ", test.name, "/", stem, ": ", nonFinite, " NaN/Inf values");
      for (const auto& l : test.layers) {
        const ImageLayer* a = image.find(l);
        const ImageLayer* b = ref.find(l);
        if (!a || !b || a->width != b->width || a->height != b->height) {
          logError("golden ", test.name, "/", stem, ": layer ", l, " missing or of another size");
          ok = false;
          continue;
        }
        const double value = metricByName(test.metric, *a, *b);
        const bool pass = value <= test.tolerance;  // NaN fails
        std::printf("%-5s %s/%s %s: %s = %.6g (tolerance %.6g)\n", pass ? "ok" : "FAIL", test.name.c_str(),
                    stem.c_str(), l.c_str(), test.metric.c_str(), value, test.tolerance);
        if (!pass) {
          ok = false;
          const std::filesystem::path base = renderDir / (stem + "." + l);
          LayeredImage one, refOne;
          one.add(*a);
          refOne.add(*b);
          writeExr(base.string() + ".test.exr", one, ExrPixelType::Float);
          writeExr(base.string() + ".reference.exr", refOne, ExrPixelType::Float);
          writePng(base.string() + ".diff.png", differenceImage(*a, *b, test.differenceScale));
          std::printf("      wrote %s.{test.exr,reference.exr,diff.png}\n", base.string().c_str());
        }
      }
      if (!ok) ++failures;
    }
  }
  if (!only.empty() && ran == 0) throw InputError(suitePath.string(), "/tests", "no test named \"" + only + "\"");
  std::fflush(stdout);
  if (failures) {
    logError(failures, " golden frame(s) failed; outputs under ", outDir.string());
    return kExitRuntimeError;
  }
  return kExitOk;
}

int compareCommand(int argc, char** argv) {
  Args args(argc, argv, 2);
  std::vector<std::string> files;
  std::string layerName = "combined", referenceLayer;
  while (!args.done()) {
    const std::string a = args.next();
    if (a == "--layer") layerName = args.value(a);
    else if (a == "--reference-layer") referenceLayer = args.value(a);
    else if (!a.empty() && a[0] == '-') throw InputError("command line", "", "unknown option " + a);
    else files.push_back(a);
  }
  if (files.size() != 2) throw InputError("command line", "", "compare needs TEST.exr and REFERENCE.exr");
  if (referenceLayer.empty()) referenceLayer = layerName;
  const LayeredImage test = readExr(files[0]);
  const LayeredImage ref = readExr(files[1]);
  auto pick = [](const LayeredImage& img, const std::string& name, const std::string& file) -> const ImageLayer& {
    if (const ImageLayer* l = img.find(name)) return *l;
    // Single-layer files (e.g. from other renderers) keep RGB(A) in the default layer.
    if (const ImageLayer* l = img.find("")) return *l;
    throw InputError(file, "", "no layer \"" + name + "\"");
  };
  const ImageLayer& a = pick(test, layerName, files[0]);
  const ImageLayer& b = pick(ref, referenceLayer, files[1]);
  if (a.width != b.width || a.height != b.height) throw InputError(files[0], "", "size differs from the reference");
  nlohmann::json out = {{"rmse", rmse(a, b)},
                        {"relmse", relMse(a, b)},
                        {"relmse_epsilon", kRelMseEpsilon},
                        {"energy_ratio", energyRatio(a, b)},
                        {"maxabs", maxAbsDiff(a, b)},
                        {"nonfinite", countNonFinite(a)}};
  std::printf("%s\n", out.dump(2).c_str());
  return kExitOk;
}

}  // namespace ml::app
