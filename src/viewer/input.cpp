#include "viewer/input.hpp"

#include <GLFW/glfw3.h>

namespace patchwork::viewer {

InputFrame Input::poll(GLFWwindow* window, bool keyboard, bool mouse) {
    InputFrame in;
    const auto down = [&](int key) { return glfwGetKey(window, key) == GLFW_PRESS; };
    double mx, my;
    glfwGetCursorPos(window, &mx, &my);
    if (keyboard) {
        in.forward = down(GLFW_KEY_W) - down(GLFW_KEY_S);
        in.right = down(GLFW_KEY_D) - down(GLFW_KEY_A);
        in.up = down(GLFW_KEY_SPACE) - down(GLFW_KEY_C);
        in.run = down(GLFW_KEY_LEFT_SHIFT);
        in.quit = down(GLFW_KEY_ESCAPE);
        const bool f = down(GLFW_KEY_F), g = down(GLFW_KEY_G), tab = down(GLFW_KEY_TAB);
        in.toggle_walk = f && !f_was_, in.toggle_wireframe = g && !g_was_, in.toggle_panel = tab && !tab_was_;
        f_was_ = f, g_was_ = g, tab_was_ = tab;
        for (int k = 0; k < 4; ++k)
            if (down(GLFW_KEY_1 + k)) in.mode = static_cast<render::ViewMode>(k);
        if (down(GLFW_KEY_5)) in.mode = render::ViewMode::Level;
        if (mouse && glfwGetMouseButton(window, GLFW_MOUSE_BUTTON_RIGHT) == GLFW_PRESS)
            in.look_dx = mx - last_x_, in.look_dy = my - last_y_;
    }
    last_x_ = mx, last_y_ = my;
    return in;
}

} // namespace patchwork::viewer
