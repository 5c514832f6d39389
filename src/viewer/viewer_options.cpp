#include "viewer/viewer_options.hpp"

#include "cli/command_line.hpp"

#include <algorithm>
#include <iterator>

namespace patchwork::viewer {

namespace {

const char* const kDescription =
    "Opens the world. Controls: W A S D move, mouse with the right button held looks, Shift runs,\n"
    "Space / C up and down (fly), F toggles walk and fly, 1-4 view modes (final, normal, height,\n"
    "fields), 5 tiles coloured by level, G wireframe, Tab the panel, Esc quits. The world is drawn to\n"
    "the view distance as a level-of-detail quadtree whose tiles are within the pixel error on screen.\n"
    "Headless runs: --frames N quits after N frames, --autopilot flies a fixed path, --screenshot\n"
    "writes the last frame.\n";

// The view modes by their command-line names, in render::ViewMode's order.
const char* const kModeNames[] = {"final", "normal", "height", "fields", "level"};

} // namespace

std::optional<ViewerOptions> parse_viewer_options(int argc, char** argv) {
    ViewerOptions o;
    cli::CommandLine cl("patchwork-viewer", "", kDescription);
    int64_t radius_m = 30000, radius_alias_m = 30000;
    int pilot_speed_m = 14, pilot_height_m = 70, pilot_pitch_deg = -11;
    size_t budget_mb = 2;
    std::string mode_name = "final";
    cl.integer("frames", o.frames, 1, 100000000, "N", "quit after N frames").default_text("");
    cl.flag("autopilot", o.autopilot, "fly a fixed path");
    cl.integer("autopilot-speed", pilot_speed_m, 1, 1000, "M", "the autopilot's speed, metres a frame");
    cl.integer("autopilot-height", pilot_height_m, 2, 10000, "M", "the autopilot's height over the ground, metres");
    cl.integer("autopilot-pitch", pilot_pitch_deg, -89, 89, "DEG", "the autopilot's pitch, degrees");
    cl.text("screenshot", o.screenshot, "FILE.png", "write the last frame");
    cl.text("stats-json", o.stats_json, "FILE", "write frame and streaming figures");
    cl.integer("width", o.width, 64, 8192, "W", "the window's width, pixels");
    cl.integer("height", o.height, 64, 8192, "H", "the window's height, pixels");
    cl.integer("view-distance", radius_m, 100, 1000000, "M", "how far the world is drawn, metres");
    cl.integer("radius", radius_alias_m, 100, 1000000, "M", "the older name of --view-distance").default_text("");
    cl.number("pixel-error", o.pixel_error, 0.2, 64.0, "PX", "the largest error of a tile on screen, pixels");
    cl.integer("upload-budget-mb", budget_mb, 1, 4096, "MB", "tile data uploaded per frame, at most");
    cl.number("upload-budget-ms", o.upload_budget_ms, 0.0, 1000.0, "MS",
              "GL time spent on uploads per frame, at most (the first tile of a frame always goes)");
    cl.choice("mode", mode_name, std::vector<std::string>(std::begin(kModeNames), std::end(kModeNames)), "the view");
    cl.flag("wireframe", o.wireframe, "draw the wireframe");
    std::string cache_path;
    cl.text("cache", cache_path, "FILE", "read baked tiles (patchwork bake) instead of generating them; missing or corrupt ones are generated");
    cl.flag("wait-for-tiles", o.wait_for_tiles, "let the workers finish each frame's requests before the frame (reproducible headless runs)");
    cl.add_world_options();
    if (!cl.parse(std::vector<std::string>(argv + 1, argv + argc))) return std::nullopt;
    o.world = cl.world();
    o.view_distance_m = static_cast<double>(cl.given("view-distance") || !cl.given("radius") ? radius_m : radius_alias_m);
    o.upload_budget_bytes = budget_mb << 20;
    o.pilot.speed_m = pilot_speed_m;
    o.pilot.height_m = pilot_height_m;
    o.pilot.pitch_rad = pilot_pitch_deg * 3.14159265358979 / 180.0;
    o.mode = static_cast<render::ViewMode>(std::find(std::begin(kModeNames), std::end(kModeNames), mode_name) - std::begin(kModeNames));
    if (cl.given("cache")) o.cache_path = cache_path;
    return o;
}

} // namespace patchwork::viewer
