// The viewer's camera: where the eye is and where it looks, moved by the keys and the mouse in
// fly or walk mode, or along the autopilot's fixed path. The ground holds it: never below the
// ground (the terrain or the water surface) + 2 m in flight, 1.7 m over it walking.
#pragma once

#include "patchwork/terrain.hpp"
#include "viewer/input.hpp"
#include "viewer/viewer_options.hpp"

#include <glm/vec3.hpp>

namespace patchwork::viewer {

/// Eye heights over the ground, metres.
inline constexpr double kWalkEyeHeight = 1.7, kFlyClearance = 2.0;

struct Camera {
    glm::dvec3 eye{128.0, 60.0, 128.0};  ///< world metres, y up
    double yaw = 0.6, pitch = -0.25;      ///< radians: yaw from +x towards +z, pitch up from level
    bool walk = false;
    /// The unit view direction.
    glm::vec3 forward() const;
};

/// The ground under a point: the terrain, or the water surface where it is higher (metres).
double ground_at(const Terrain& terrain, double x_m, double z_m);

/// The autopilot's frame `frame`: `path.speed_m` metres along its heading, easing towards
/// `path.height_m` over the ground (at once on frame 0).
void fly_autopilot(Camera& camera, const AutopilotPath& path, const Terrain& terrain, int64_t frame);

/// A frame of the keys and mouse over `dt` seconds: moves along the view's heading at 60 m/s
/// flying or 6 m/s walking (5× with Shift), looks with the mouse (pitch within ±1.5 rad), then
/// keeps the eye over the ground.
void move_by_input(Camera& camera, const InputFrame& input, double dt, const Terrain& terrain);

} // namespace patchwork::viewer
