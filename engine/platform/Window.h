#pragma once
// A GLFW window with an OpenGL 4.5 core (debug) context, for the desktop viewer. Input is exposed through
// plain callbacks and GLFW key codes so that app/ can bind hotkeys without seeing window-system details.
#include <functional>
#include <string>

#include <glm/glm.hpp>

#include "platform/GlContext.h"

struct GLFWwindow;

namespace ml {

class Window final : public GlContext {
 public:
  Window(int width, int height, const std::string& title, bool debug = true);
  ~Window() override;
  Window(const Window&) = delete;
  Window& operator=(const Window&) = delete;

  void makeCurrent() override;
  std::string platformName() const override { return "glfw"; }

  bool shouldClose() const;
  void requestClose();
  void swapBuffers();
  void pollEvents();
  // Sleeps until an event arrives or the timeout passes (a minimised window: nothing to draw).
  void waitEvents(double timeoutSeconds);
  bool iconified() const;
  void setTitle(const std::string& title);
  void setClipboard(const std::string& text);
  glm::ivec2 framebufferSize() const;

  bool keyDown(int glfwKey) const;
  bool mouseButtonDown(int glfwButton) const;
  glm::dvec2 cursorPosition() const;
  // The GLFW window, for UI libraries that bind to it (the viewer's HUD).
  GLFWwindow* handle() const { return mWindow; }

  // key: GLFW key code; action: GLFW_PRESS / GLFW_RELEASE / GLFW_REPEAT; mods: GLFW modifier bits.
  std::function<void(int key, int action, int mods)> onKey;
  std::function<void(double dx, double dy)> onScroll;

 private:
  GLFWwindow* mWindow = nullptr;
};

}  // namespace ml
