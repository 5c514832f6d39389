#include "viewer/window.hpp"

#include "patchwork/error.hpp"

#include <GLFW/glfw3.h>

namespace patchwork::viewer {

Window::Window(int width, int height, bool vsync) {
    if (!glfwInit()) throw Error("cannot initialise GLFW (is there a display? run under xvfb-run for headless use)");
    glfwWindowHint(GLFW_CONTEXT_VERSION_MAJOR, 4);
    glfwWindowHint(GLFW_CONTEXT_VERSION_MINOR, 5);
    glfwWindowHint(GLFW_OPENGL_PROFILE, GLFW_OPENGL_CORE_PROFILE);
    glfwWindowHint(GLFW_OPENGL_FORWARD_COMPAT, GLFW_TRUE);
    window_ = glfwCreateWindow(width, height, "Patchwork", nullptr, nullptr);
    if (!window_) {
        glfwTerminate();
        throw Error("cannot open an OpenGL 4.5 core window");
    }
    glfwMakeContextCurrent(window_);
    glfwSwapInterval(vsync ? 1 : 0);
}

Window::~Window() {
    glfwDestroyWindow(window_);
    glfwTerminate();
}

bool Window::should_close() const { return glfwWindowShouldClose(window_); }
void Window::request_close() { glfwSetWindowShouldClose(window_, 1); }
void Window::framebuffer_size(int& width, int& height) const { glfwGetFramebufferSize(window_, &width, &height); }
void Window::poll_events() { glfwPollEvents(); }
void Window::swap_buffers() { glfwSwapBuffers(window_); }

} // namespace patchwork::viewer
