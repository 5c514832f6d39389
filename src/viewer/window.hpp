// The viewer's window: GLFW and an OpenGL 4.5 core context, made current on the calling (main)
// thread, created and destroyed as a pair; a failure at any step undoes the ones before it.
#pragma once

struct GLFWwindow;

namespace patchwork::viewer {

class Window {
public:
    /// Opens a window of `width` × `height` pixels titled "Patchwork". `vsync` off for headless
    /// runs of a fixed number of frames. Throws patchwork::Error when GLFW cannot start (no
    /// display) or the driver has no OpenGL 4.5 core context.
    Window(int width, int height, bool vsync);
    ~Window();
    Window(const Window&) = delete;
    Window& operator=(const Window&) = delete;

    GLFWwindow* handle() const { return window_; }
    bool should_close() const;
    void request_close();
    /// The framebuffer's size in pixels, which may differ from the window's.
    void framebuffer_size(int& width, int& height) const;
    void poll_events();
    void swap_buffers();

private:
    GLFWwindow* window_ = nullptr;
};

} // namespace patchwork::viewer
