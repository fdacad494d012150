#pragma once
// Minimal levelled logging to stderr. Messages are whole lines; the level can be raised to silence info output.
#include <sstream>
#include <string>

namespace ml {

enum class LogLevel { Debug = 0, Info = 1, Warning = 2, Error = 3, Quiet = 4 };

void setLogLevel(LogLevel level);
LogLevel logLevel();
void logMessage(LogLevel level, const std::string& message);

template <typename... Args>
std::string concat(const Args&... args) {
  std::ostringstream s;
  (s << ... << args);
  return s.str();
}

template <typename... Args>
void logDebug(const Args&... args) { if (logLevel() <= LogLevel::Debug) logMessage(LogLevel::Debug, concat(args...)); }
template <typename... Args>
void logInfo(const Args&... args) { if (logLevel() <= LogLevel::Info) logMessage(LogLevel::Info, concat(args...)); }
template <typename... Args>
void logWarning(const Args&... args) { logMessage(LogLevel::Warning, concat(args...)); }
template <typename... Args>
void logError(const Args&... args) { logMessage(LogLevel::Error, concat(args...)); }

}  // namespace ml
