#include "core/Log.h"

#include <atomic>
#include <cstdio>
#include <mutex>

namespace ml {

namespace {
std::atomic<LogLevel> gLevel{LogLevel::Info};
std::mutex gMutex;
}  // namespace

void setLogLevel(LogLevel level) { gLevel = level; }
LogLevel logLevel() { return gLevel; }

void logMessage(LogLevel level, const std::string& message) {
  if (level < gLevel) return;
  static const char* kPrefix[] = {"debug: ", "", "warning: ", "error: ", ""};
  std::lock_guard<std::mutex> lock(gMutex);
  std::fprintf(stderr, "%s%s\n", kPrefix[static_cast<int>(level)], message.c_str());
  std::fflush(stderr);
}

}  // namespace ml
