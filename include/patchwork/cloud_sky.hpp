// The sky's clouds to the horizon, for the viewer (DESIGN.md §8: clouds to the horizon).
//
// Clouds belong to level-0 tiles (scatter.hpp, tile_clouds), but a level-0 tile is drawn only a
// kilometre or so away. Their rule does not depend on the terrain, so the sky enumerates it
// directly over every level-0 tile within `distance_m` of the camera, whatever level the
// ground there is drawn at, and hands a renderer instance arrays per cloud shape: near clouds
// for the detailed meshes, far ones for coarse meshes of the same shapes. Plain C++, no GL.
#pragma once

#include "patchwork/instances.hpp"
#include "patchwork/tile_coord.hpp"
#include "patchwork/world_params.hpp"

#include <glm/vec3.hpp>

#include <array>
#include <vector>

namespace patchwork {

class CloudSky {
public:
    /// distance_m: farthest cloud drawn [Units: metres] [Limit: > 0]; near_m: clouds nearer
    /// than this use the detailed shapes [Units: metres].
    CloudSky(const WorldParams& params, double distance_m, double near_m);

    /// Per shape (index = Instance::variant), 8 floats per cloud: position relative to the
    /// camera (metres), scale, rotation quaternion (x, y, z, w).
    using ShapeInstances = std::array<std::vector<float>, kCloudShapes>;

    /// Recomputes the instances for a camera: clouds within the distance and inside the cone of
    /// half-angle acos(cos_half_angle) around `forward` (a cheap frustum: pass the half
    /// diagonal field of view plus a margin). Cost: the cull over the cached clouds; the cache
    /// (every cloud in the disk) is rebuilt when the camera enters another level-0 tile.
    void update(const glm::dvec3& camera, const glm::dvec3& forward, double cos_half_angle);

    const ShapeInstances& near() const { return near_; }
    const ShapeInstances& far() const { return far_; }
    size_t visible() const { return visible_; }
    double distance_m() const { return distance_; }

private:
    struct WorldCloud {
        glm::dvec3 position;
        float scale;
        float rot_y, rot_w;  // the yaw as a quaternion about y
        uint32_t shape;
    };
    WorldParams params_;
    double distance_, near_distance_;
    bool cached_ = false;
    TileCoord cached_tile_;
    std::vector<WorldCloud> clouds_;
    ShapeInstances near_, far_;
    size_t visible_ = 0;
};

} // namespace patchwork
