#include "viewer/camera.hpp"

#include <algorithm>
#include <cmath>

namespace patchwork::viewer {

glm::vec3 Camera::forward() const {
    return glm::vec3(static_cast<float>(std::cos(pitch) * std::cos(yaw)), static_cast<float>(std::sin(pitch)),
                     static_cast<float>(std::cos(pitch) * std::sin(yaw)));
}

double ground_at(const Terrain& terrain, double x_m, double z_m) {
    return std::max(terrain.height_at_m(x_m, z_m), terrain.params().water.level_m);
}

void fly_autopilot(Camera& camera, const AutopilotPath& path, const Terrain& terrain, int64_t frame) {
    camera.eye.x += path.speed_m * std::cos(path.heading_rad);
    camera.eye.z += path.speed_m * std::sin(path.heading_rad);
    const double target = ground_at(terrain, camera.eye.x, camera.eye.z) + path.height_m;
    camera.eye.y = frame == 0 ? target : 0.9 * camera.eye.y + 0.1 * target;
    camera.yaw = path.heading_rad;
    camera.pitch = path.pitch_rad;
}

void move_by_input(Camera& camera, const InputFrame& in, double dt, const Terrain& terrain) {
    if (in.toggle_walk) camera.walk = !camera.walk;
    const double speed = (camera.walk ? 6.0 : 60.0) * (in.run ? 5.0 : 1.0) * dt;
    const glm::dvec3 f(std::cos(camera.yaw), 0.0, std::sin(camera.yaw)), r(-std::sin(camera.yaw), 0.0, std::cos(camera.yaw));
    camera.eye += f * (speed * in.forward) + r * (speed * in.right);
    if (!camera.walk) camera.eye.y += speed * in.up;
    camera.yaw += in.look_dx * 0.004;
    camera.pitch = std::clamp(camera.pitch - in.look_dy * 0.004, -1.5, 1.5);
    const double ground = ground_at(terrain, camera.eye.x, camera.eye.z);
    if (camera.walk) camera.eye.y = ground + kWalkEyeHeight;
    else camera.eye.y = std::max(camera.eye.y, ground + kFlyClearance);
}

} // namespace patchwork::viewer
