// What patchwork-viewer is asked for: every option of its command line, checked before a window
// opens.
#pragma once

#include "patchwork/world_params.hpp"
#include "render/renderer.hpp"

#include <cstddef>
#include <cstdint>
#include <optional>
#include <string>
#include <vector>

namespace patchwork::viewer {

/// The fixed path --autopilot flies.
struct AutopilotPath {
    double speed_m = 14.0;     ///< metres a frame along the heading
    double height_m = 70.0;    ///< over the ground
    double pitch_rad = -0.19;  ///< the look, down from level
    double heading_rad = 0.35; ///< the direction of flight, from +x towards +z
};

struct ViewerOptions {
    WorldParams world;
    int64_t frames = 0;             ///< quit after this many frames (0: when the window closes)
    bool autopilot = false;
    AutopilotPath pilot;
    std::string screenshot;         ///< PNG of the last frame (empty: none)
    std::string stats_json;         ///< frame and streaming figures (empty: none)
    int width = 1280, height = 720; ///< the window, pixels
    double view_distance_m = 30000.0;
    double pixel_error = 2.0;       ///< the largest error of a tile on screen, pixels
    size_t upload_budget_bytes = size_t{2} << 20;  ///< tile data uploaded a frame
    double upload_budget_ms = 1.5;  ///< GL time spent on uploads a frame
    render::ViewMode mode = render::ViewMode::Final;
    bool wireframe = false;
    std::optional<std::string> cache_path;  ///< a baked cache to read tiles from
    bool wait_for_tiles = false;    ///< let the workers finish each frame's requests first (reproducible runs)
};

/// Parses argv[1..argc); nullopt when --help was printed. Throws cli::UsageError for a bad
/// argument and patchwork::Error for a bad world.
std::optional<ViewerOptions> parse_viewer_options(int argc, char** argv);

} // namespace patchwork::viewer
