// The world as the viewer streams it, one frame at a time (DESIGN.md §6, §8): the level-of-detail
// cut for the camera, the tiles it asks the streamer for (and, once the cut is all there, its
// parents as stand-ins), the uploads within the frame's budget, the drawn set, the restitching of
// tiles whose neighbours changed, and the sky's clouds. The main thread calls every member; the
// tiles are built, read from the cache and stitched on workers.
#pragma once

#include "lod/lod_selection.hpp"
#include "lod/stitch_scheduler.hpp"
#include "lod/tile_streamer.hpp"
#include "patchwork/cloud_sky.hpp"
#include "patchwork/terrain.hpp"
#include "render/renderer.hpp"
#include "render/viewer_tile.hpp"
#include "viewer/camera.hpp"

#include <glm/vec3.hpp>

#include <map>
#include <memory>
#include <optional>
#include <string>
#include <vector>

namespace patchwork::viewer {

/// How far trees, hedgerows and sheep are drawn (level-0 tiles reach this far; the objects fade
/// out over its last 30%). A 6 m tree is about 4 px tall there in a 720-line, 60° view.
inline constexpr double kObjectDistance = 1000.0;
/// How far the sky's clouds are drawn: a 50 m cloud is about 2 px there; the detailed shapes
/// serve the nearest kilometres.
inline constexpr double kCloudDistance = 15000.0, kCloudNear = 2500.0;

/// What a frame asks of the streaming.
struct FrameRequest {
    Camera camera;
    int width = 1, height = 1;        ///< the viewport, pixels
    double pixel_error = 2.0;         ///< pixels
    double view_distance_m = 30000.0;
    size_t upload_budget_bytes = size_t{2} << 20;
    double upload_budget_ms = 1.5;
    bool wait_for_tiles = false;      ///< finish the workers' jobs within the frame (reproducible runs)
};

/// Main-thread time of a frame's streaming, milliseconds.
struct FrameTimes {
    double lod_ms = 0.0;       ///< selection, the streamer's update, the drawn set, the stitch jobs
    double tiles_ms = 0.0;     ///< uploading new tiles
    double stitched_ms = 0.0;  ///< uploading stitched terrain
    double clouds_ms = 0.0;    ///< the sky's clouds
};

class ViewerWorld {
public:
    /// The world of `params` (valid), reading baked tiles from `cache` when given (opened
    /// read-only, shared by the workers; a cache of another world is refused).
    ViewerWorld(const WorldParams& params, const std::optional<std::string>& cache);
    ~ViewerWorld();

    /// One frame: streams, uploads into `renderer` and restitches for the camera.
    FrameTimes update(const FrameRequest& request, render::Renderer& renderer);

    /// Starts over with another world (the panel's Generate): drops every tile from `renderer`,
    /// waits for the workers; a cache of another world is closed.
    void regenerate(const WorldParams& params, render::Renderer& renderer);

    const WorldParams& params() const { return params_; }
    const Terrain& terrain() const { return *terrain_; }
    const DrawnCut& drawn() const { return drawn_; }
    /// Whether every tile of the last frame's cut was uploaded.
    bool cut_complete() const { return cut_complete_; }
    StreamerStats stats() { return streamer_->stats(); }
    /// The heap bytes the uploaded tiles hold on this side (ViewerTile::held_bytes): kept for
    /// restitching; the streamer's in-flight and recently dropped tiles are not counted.
    size_t uploaded_tile_bytes() const;
    /// A build failure not reported yet ("tile L<level> (x, z): message"), once each.
    std::optional<std::string> new_failure();

private:
    struct SharedCache;
    using Streamer = TileStreamer<ViewerTile>;

    void start(const WorldParams& params);
    std::vector<TileKey> select(const FrameRequest& request);
    size_t upload_tiles(const FrameRequest& request, render::Renderer& renderer);
    void upload_stitched(const FrameRequest& request, size_t sent, render::Renderer& renderer);
    void update_sky(const FrameRequest& request, render::Renderer& renderer);

    WorldParams params_;
    std::shared_ptr<const Terrain> terrain_;
    std::shared_ptr<SharedCache> cache_;
    std::unique_ptr<Streamer> streamer_;
    std::unique_ptr<StitchScheduler> stitcher_;
    std::unique_ptr<CloudSky> sky_;
    LodWorld lod_;
    std::optional<LodCut> cut_;
    DrawnCut drawn_;
    std::map<TileKey, std::shared_ptr<const ViewerTile>> uploaded_;
    bool cut_complete_ = false;
    glm::dvec3 sky_eye_{0.0}, sky_dir_{1.0, 0.0, 0.0};  // where the sky's instances were made
    bool sky_fresh_ = false;
    uint64_t failures_reported_ = 0;
};

} // namespace patchwork::viewer
