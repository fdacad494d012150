#pragma once
// Shared by the libFuzzer targets (tests/fuzz/fuzz_*.cpp): each input is written to a file in a private temporary
// folder and handed to the loader under test, as a user's file would be. A loader may refuse its input only with
// ml::InputError (exit status 2 in the program); any other exception escaping it is a finding, and so is a crash,
// a leak, a hang or an allocation past libFuzzer's -rss_limit_mb.
#include <unistd.h>

#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <exception>
#include <filesystem>
#include <fstream>
#include <string>

#include "core/Error.h"
#include "core/Log.h"

namespace ml::fuzz {

// /dev/shm when it exists (no disk traffic per input), else the system temporary folder; one folder per process.
inline const std::filesystem::path& workDir() {
  static const std::filesystem::path dir = [] {
    std::filesystem::path base = std::filesystem::exists("/dev/shm") ? std::filesystem::path("/dev/shm")
                                                                     : std::filesystem::temp_directory_path();
    std::filesystem::path d = base / ("manylights-fuzz-" + std::to_string(::getpid()));
    std::filesystem::create_directories(d);
    return d;
  }();
  return dir;
}

inline std::filesystem::path writeFile(const std::string& name, const uint8_t* data, size_t size) {
  const std::filesystem::path p = workDir() / name;
  std::ofstream out(p, std::ios::binary | std::ios::trunc);
  out.write(reinterpret_cast<const char*>(data), static_cast<std::streamsize>(size));
  return p;
}

inline std::filesystem::path writeText(const std::string& name, const std::string& text) {
  return writeFile(name, reinterpret_cast<const uint8_t*>(text.data()), text.size());
}

// Runs one input through the loader: InputError is the expected refusal; anything else aborts with the message
// (libFuzzer then keeps the input as a crash reproducer).
template <class F>
int runOne(const char* target, F&& f) {
  try {
    f();
  } catch (const ml::InputError&) {
    // refused with a message naming the file and field: the behaviour we want
  } catch (const std::exception& e) {
    std::fprintf(stderr, "%s: not an InputError (the program would exit 1, not 2): %s\n", target, e.what());
    std::abort();
  }
  return 0;
}

// Loaders log warnings (e.g. skipped glTF primitives); at millions of inputs that is noise.
inline void quietLogs() { ml::setLogLevel(ml::LogLevel::Error); }

}  // namespace ml::fuzz
