#pragma once
// GL_KHR_debug output: messages go to the log; errors are counted so tests and `--gl-strict` runs can fail on any.
#include <cstddef>
#include <string>

namespace ml::gl {

// Enables synchronous debug output on the current context (a no-op if the context has no debug support).
void enableDebugOutput();
size_t debugErrorCount();
void resetDebugErrorCount();
// Also polls glGetError; throws RuntimeError naming `where` if any GL error was seen since the last reset.
void throwOnErrors(const std::string& where);

}  // namespace ml::gl
