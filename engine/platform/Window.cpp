#include <glad/gl.h>
#define GLFW_INCLUDE_NONE
#include <GLFW/glfw3.h>

#include "platform/Window.h"

#include "core/Error.h"
#include "core/Log.h"

namespace ml {

namespace {
void glfwErrorCallback(int code, const char* description) { logWarning("GLFW error ", code, ": ", description); }
}  // namespace

Window::Window(int width, int height, const std::string& title, bool debug) {
  glfwSetErrorCallback(glfwErrorCallback);
  if (!glfwInit()) throw RuntimeError("GLFW could not be initialised (is there a display? try xvfb-run)");
  glfwWindowHint(GLFW_CONTEXT_VERSION_MAJOR, 4);
  glfwWindowHint(GLFW_CONTEXT_VERSION_MINOR, 5);
  glfwWindowHint(GLFW_OPENGL_PROFILE, GLFW_OPENGL_CORE_PROFILE);
  glfwWindowHint(GLFW_OPENGL_FORWARD_COMPAT, GLFW_TRUE);
  glfwWindowHint(GLFW_OPENGL_DEBUG_CONTEXT, debug ? GLFW_TRUE : GLFW_FALSE);
  glfwWindowHint(GLFW_SRGB_CAPABLE, GLFW_FALSE);  // the tonemap pass writes display-encoded values itself
  mWindow = glfwCreateWindow(width, height, title.c_str(), nullptr, nullptr);
  if (!mWindow) {
    glfwTerminate();
    throw RuntimeError("GLFW could not create a window with an OpenGL 4.5 core context");
  }
  glfwSetWindowUserPointer(mWindow, this);
  glfwMakeContextCurrent(mWindow);
  glfwSwapInterval(1);
  if (!gladLoadGL(reinterpret_cast<GLADloadfunc>(glfwGetProcAddress))) {
    glfwDestroyWindow(mWindow);
    glfwTerminate();
    throw RuntimeError("glad could not load OpenGL for the GLFW window");
  }
  glfwSetKeyCallback(mWindow, [](GLFWwindow* w, int key, int, int action, int mods) {
    auto* self = static_cast<Window*>(glfwGetWindowUserPointer(w));
    if (self->onKey) self->onKey(key, action, mods);
  });
  glfwSetScrollCallback(mWindow, [](GLFWwindow* w, double dx, double dy) {
    auto* self = static_cast<Window*>(glfwGetWindowUserPointer(w));
    if (self->onScroll) self->onScroll(dx, dy);
  });
}

Window::~Window() {
  if (mWindow) glfwDestroyWindow(mWindow);
  glfwTerminate();
}

void Window::makeCurrent() { glfwMakeContextCurrent(mWindow); }
bool Window::shouldClose() const { return glfwWindowShouldClose(mWindow); }
void Window::requestClose() { glfwSetWindowShouldClose(mWindow, GLFW_TRUE); }
void Window::swapBuffers() { glfwSwapBuffers(mWindow); }
void Window::pollEvents() { glfwPollEvents(); }
void Window::waitEvents(double timeoutSeconds) { glfwWaitEventsTimeout(timeoutSeconds); }
bool Window::iconified() const { return glfwGetWindowAttrib(mWindow, GLFW_ICONIFIED) == GLFW_TRUE; }
void Window::setClipboard(const std::string& text) { glfwSetClipboardString(mWindow, text.c_str()); }

void Window::setTitle(const std::string& title) { glfwSetWindowTitle(mWindow, title.c_str()); }
glm::ivec2 Window::framebufferSize() const {
  int w = 0, h = 0;
  glfwGetFramebufferSize(mWindow, &w, &h);
  return {w, h};
}
bool Window::keyDown(int key) const { return glfwGetKey(mWindow, key) == GLFW_PRESS; }
bool Window::mouseButtonDown(int button) const { return glfwGetMouseButton(mWindow, button) == GLFW_PRESS; }
glm::dvec2 Window::cursorPosition() const {
  double x = 0, y = 0;
  glfwGetCursorPos(mWindow, &x, &y);
  return {x, y};
}

}  // namespace ml
