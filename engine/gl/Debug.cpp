#include "gl/Debug.h"

#include <cstring>

#include <atomic>

#include "core/Error.h"
#include "core/Log.h"
#include "gl/Gl.h"

namespace ml::gl {

namespace {
std::atomic<size_t> gErrorCount{0};

void GLAPIENTRY onDebugMessage(GLenum source, GLenum type, GLuint id, GLenum severity, GLsizei,
                               const GLchar* message, const void*) {
  (void)source;
  if (type == GL_DEBUG_TYPE_ERROR && std::strstr(message, "GL_OUT_OF_MEMORY")) {
    // gl::checkAllocation (gl/Memory.h) turns it into one OutOfMemory naming the allocation and the setting.
    logDebug("GL error (id ", id, "): ", message);
  } else if (type == GL_DEBUG_TYPE_ERROR) {
    ++gErrorCount;
    logError("GL error (id ", id, "): ", message);
  } else if (severity == GL_DEBUG_SEVERITY_HIGH || severity == GL_DEBUG_SEVERITY_MEDIUM) {
    logWarning("GL: ", message);
  } else if (type != GL_DEBUG_TYPE_PUSH_GROUP && type != GL_DEBUG_TYPE_POP_GROUP) {
    logDebug("GL: ", message);
  }
}
}  // namespace

void enableDebugOutput() {
  if (!GLAD_GL_KHR_debug && !glDebugMessageCallback) return;
  glEnable(GL_DEBUG_OUTPUT);
  glEnable(GL_DEBUG_OUTPUT_SYNCHRONOUS);
  glDebugMessageCallback(onDebugMessage, nullptr);
  glDebugMessageControl(GL_DONT_CARE, GL_DONT_CARE, GL_DONT_CARE, 0, nullptr, GL_TRUE);
}

size_t debugErrorCount() { return gErrorCount; }
void resetDebugErrorCount() { gErrorCount = 0; }

void throwOnErrors(const std::string& where) {
  size_t polled = 0;
  for (GLenum e = glGetError(); e != GL_NO_ERROR; e = glGetError()) {
    ++polled;
    logError("glGetError: 0x", std::hex, e, std::dec, " at ", where);
  }
  const size_t total = gErrorCount.exchange(0) + polled;
  if (total > 0) throw RuntimeError(std::to_string(total) + " OpenGL error(s) during " + where);
}

}  // namespace ml::gl
