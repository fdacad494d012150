// libFuzzer target: the settings parser (engine/core/Properties.cpp). An input starting with '{' is a settings
// object as in a scene's "render" block or a capture's "settings" (read through the strict JSON reader); any other
// input is one `--set pass.key=value` assignment per line. Every setting is then read back with its typed getter,
// which must not throw for a validated value.
#include <string>

#include "FuzzSupport.h"
#include "core/JsonReader.h"
#include "core/Properties.h"
#include "render/BuiltinProperties.h"

extern "C" int LLVMFuzzerInitialize(int*, char***) {
  ml::fuzz::quietLogs();
  (void)ml::builtinProperties();
  return 0;
}

namespace {
void readBack(const ml::Settings& s) {
  for (const auto& [key, spec] : s.registry().all()) {
    switch (spec.type) {
      case ml::PropertyType::Bool: (void)s.getBool(key); break;
      case ml::PropertyType::Int: (void)s.getInt(key); break;
      case ml::PropertyType::Float: (void)s.getFloat(key); break;
      case ml::PropertyType::Enum: (void)s.getEnum(key); break;
      case ml::PropertyType::Int2: (void)s.getInt2(key); break;
    }
  }
  (void)s.toJson().dump();
}
}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  const std::string text(reinterpret_cast<const char*>(data), size);
  ml::Settings settings(ml::builtinProperties());
  ml::fuzz::runOne("fuzz_settings", [&] {
    if (!text.empty() && text[0] == '{') {
      settings.setFromJson(ml::parseJsonText(text, "fuzz.json"), "fuzz.json", "/render", "render");
    } else {
      size_t start = 0;
      while (start <= text.size()) {
        const size_t end = std::min(text.find('\n', start), text.size());
        settings.setFromString(text.substr(start, end - start));
        start = end + 1;
      }
    }
  });
  // Whatever was accepted before a refusal stays valid: every getter works on it.
  try {
    readBack(settings);
  } catch (const std::exception& e) {
    std::fprintf(stderr, "fuzz_settings: a stored value does not read back: %s\n", e.what());
    std::abort();
  }
  return 0;
}
