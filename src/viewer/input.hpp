// The viewer's keyboard and mouse, read from GLFW once a frame into plain state: which way to
// move, the look's change, and the keys that toggle something on the press (not while held).
// The press detection keeps the last frame's keys here, not in statics.
#pragma once

#include "render/renderer.hpp"

#include <optional>

struct GLFWwindow;

namespace patchwork::viewer {

/// One frame of input.
struct InputFrame {
    int forward = 0, right = 0, up = 0;  ///< -1, 0 or 1: W/S, D/A, Space/C
    bool run = false;                    ///< Shift held
    double look_dx = 0.0, look_dy = 0.0; ///< mouse movement with the right button held, pixels
    bool toggle_walk = false, toggle_wireframe = false, toggle_panel = false;  ///< F, G, Tab pressed
    std::optional<render::ViewMode> mode;  ///< 1-5 held
    bool quit = false;                     ///< Esc
};

class Input {
public:
    /// Reads the keys and the mouse. The keyboard is left to the panel when `keyboard` is false
    /// (then nothing moves or toggles), the mouse when `mouse` is false.
    InputFrame poll(GLFWwindow* window, bool keyboard, bool mouse);

private:
    bool f_was_ = false, g_was_ = false, tab_was_ = false;
    double last_x_ = 0.0, last_y_ = 0.0;
};

} // namespace patchwork::viewer
