// Dear ImGui over the viewer's window: its context and its GLFW and OpenGL 3 backends, made and
// shut down as a pair (the backends are Debian's libimgui-dev sources). One frame of widgets is
// built between begin_frame() and end_frame().
#pragma once

struct GLFWwindow;

namespace patchwork::viewer {

class ImGuiLayer {
public:
    /// The window must outlive the layer (the viewer declares the layer after the window).
    explicit ImGuiLayer(GLFWwindow* window);
    ~ImGuiLayer();
    ImGuiLayer(const ImGuiLayer&) = delete;
    ImGuiLayer& operator=(const ImGuiLayer&) = delete;

    void begin_frame();
    /// Draws the frame's widgets over what the renderer drew.
    void end_frame();
    /// Whether the widgets take the keyboard or the mouse this frame (the camera then leaves them).
    bool wants_keyboard() const;
    bool wants_mouse() const;
};

} // namespace patchwork::viewer
