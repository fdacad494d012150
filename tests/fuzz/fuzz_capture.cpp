// libFuzzer target: the capture-script loader (app/CaptureScript.cpp) and its expansion into jobs (sweeps).
#include "CaptureScript.h"
#include "FuzzFixtures.h"
#include "render/BuiltinProperties.h"

extern "C" int LLVMFuzzerInitialize(int*, char***) { return ml::fuzz::initializeSceneTarget(); }

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  const auto file = ml::fuzz::writeFile("input.json", data, size);
  return ml::fuzz::runOne("fuzz_capture", [&] {
    const ml::app::CaptureScript script = ml::app::loadCaptureScript(file, ml::builtinProperties());
    const auto jobs = ml::app::expandCapture(script);
    if (jobs.empty()) std::abort();  // a validated script always has at least one frame
  });
}
