#include "patchwork/cloud_sky.hpp"

#include "tile/scatter.hpp"

#include <cmath>

namespace patchwork {

CloudSky::CloudSky(const WorldParams& params, double distance_m, double near_m)
    : params_(params), distance_(distance_m), near_distance_(near_m) {}

void CloudSky::update(const glm::dvec3& camera, const glm::dvec3& forward, double cos_half_angle) {
    const double S = params_.tile.size_m;
    const TileCoord here{static_cast<int64_t>(std::floor(camera.x / S)), static_cast<int64_t>(std::floor(camera.z / S))};
    if (!cached_ || here != cached_tile_) {
        // Every cloud whose tile lies within the distance (plus a tile) of the camera's tile.
        clouds_.clear();
        const int64_t r = static_cast<int64_t>(std::ceil(distance_ / S)) + 1;
        std::vector<CloudAnchor> anchors;
        for (int64_t z = here.z - r; z <= here.z + r; ++z)
            for (int64_t x = here.x - r; x <= here.x + r; ++x) {
                tile_clouds(params_, {x, z}, anchors);
                for (const CloudAnchor& a : anchors)
                    clouds_.push_back({glm::dvec3(static_cast<double>(x) * S + a.position.x, a.position.y, static_cast<double>(z) * S + a.position.z),
                                       a.scale, std::sin(0.5f * a.yaw), std::cos(0.5f * a.yaw), a.variant});
            }
        cached_ = true;
        cached_tile_ = here;
    }
    for (auto& v : near_) v.clear();
    for (auto& v : far_) v.clear();
    visible_ = 0;
    const double fl = std::sqrt(forward.x * forward.x + forward.y * forward.y + forward.z * forward.z);
    const glm::dvec3 f = fl > 0 ? forward / fl : glm::dvec3(1, 0, 0);
    for (const WorldCloud& c : clouds_) {
        const glm::dvec3 d = c.position - camera;
        const double len = std::sqrt(d.x * d.x + d.y * d.y + d.z * d.z);
        if (len > distance_) continue;
        // A cloud is up to ~90 m across: keep it while any of it may be inside the cone.
        if (len > 100.0 && (d.x * f.x + d.y * f.y + d.z * f.z) / len < cos_half_angle) continue;
        std::vector<float>& out = (len < near_distance_ ? near_ : far_)[c.shape];
        out.insert(out.end(), {static_cast<float>(d.x), static_cast<float>(d.y), static_cast<float>(d.z), c.scale, 0.0f, c.rot_y, 0.0f, c.rot_w});
        ++visible_;
    }
}

} // namespace patchwork
