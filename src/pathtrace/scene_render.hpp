// Offscreen images of the world on the CPU: the paper's correctness views (grey by normal, grey
// by height, flat shading, the simplified mesh's wireframe, the field patchwork, tree and sheep
// placement, the final colours) by ray casting, and its quality images by path tracing (sun and
// sky light, soft shadows, diffuse materials from the flat colours, slightly glossy water, clouds
// casting shadows, filmic tone mapping). Rays are traced with Embree; image tiles are rendered
// on oneTBB workers. Embree is included by src/pathtrace/scene_render.cpp only.
#pragma once

#include "patchwork/region.hpp"
#include "patchwork/tile.hpp"

#include <glm/vec3.hpp>

#include <cstdint>
#include <functional>
#include <memory>
#include <span>
#include <string>
#include <vector>

namespace patchwork {

enum class RenderMode { Normal, Height, Flat, Wire, Fields, Trees, Sheep, Final, Pathtrace };

/// Parses "normal", "height", "flat", "wire", "fields", "trees", "sheep", "final", "pathtrace";
/// throws patchwork::Error otherwise.
RenderMode parse_render_mode(const std::string& name);

struct RenderCamera {
    glm::dvec3 eye{0.0};      ///< metres, in the frame of the region's minimum corner
    glm::dvec3 look_at{0.0};
    double fov_deg = 55.0;    ///< vertical field of view
};

struct RenderOptions {
    RenderMode mode = RenderMode::Final;
    int width = 960, height = 540;
    int spp = 16;             ///< path tracing: samples per pixel
    int max_bounces = 3;      ///< path tracing
    /// Distance where the aerial haze is complete [Units: metres]; 0: the scene's farthest
    /// corner from the eye. The haze starts at a tenth of it.
    double haze_end_m = 0.0;
    std::function<void(double)> progress;  ///< fraction done, from the calling thread
};

struct RenderImage {
    int width = 0, height = 0;
    std::vector<uint8_t> rgb;        ///< 8-bit sRGB, rows from the top
    std::vector<float> hit_height;   ///< world height of the first hit per pixel (NaN: sky)
};

/// The triangles of a region (terrain, water, objects, clouds) ready for ray tracing.
class RenderScene {
public:
    /// Builds the scene from `tiles` of `region` (each tile's objects expanded into triangles,
    /// clouds meshed). Coordinates are metres from the region's minimum corner.
    RenderScene(std::span<const Tile> tiles, const TileRegion& region);
    /// Tiles of any level (a level-of-detail selection), with their terrain as drawn
    /// (`terrain[k]` for tiles[k], stitched; empty: the tiles' own). Coordinates are metres from
    /// the world point `origin` (y ignored).
    RenderScene(std::span<const Tile> tiles, std::span<const TileMesh> terrain, const glm::dvec3& origin);
    ~RenderScene();
    RenderScene(const RenderScene&) = delete;
    RenderScene& operator=(const RenderScene&) = delete;

    /// A view over the region: from a corner, above the terrain, towards the centre.
    RenderCamera default_camera() const;
    RenderImage render(const RenderCamera& camera, const RenderOptions& options) const;

    size_t triangle_count() const;

private:
    struct Impl;
    std::unique_ptr<Impl> impl_;
};

} // namespace patchwork
