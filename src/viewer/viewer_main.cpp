// patchwork-viewer: walk an endless landscape. Tiles stream in ahead of the camera and out
// behind it on worker threads; the main thread handles input, uploads finished tiles within a
// per-frame byte budget, and renders. `--frames N --autopilot` flies a fixed path headlessly
// (under Xvfb for tests) and can write a screenshot and a stats file.
#include "cli/command_line.hpp"
#include "cli/json_output.hpp"
#include "cli/run_stats.hpp"

#include "render/renderer.hpp"

#include "patchwork/cached_tile.hpp"
#include "patchwork/tile_cache.hpp"
#include "patchwork/build_tile.hpp"
#include "patchwork/cloud_model.hpp"
#include "patchwork/cloud_sky.hpp"
#include "tile/color_mapper.hpp"
#include "tile/grid_mesh.hpp"
#include "scene/image_heightfield.hpp"
#include "lod/lod_stitch.hpp"
#include "lod/lod_world.hpp"
#include "lod/tile_streamer.hpp"

#include <tbb/scalable_allocator.h>
#include <tbb/concurrent_queue.h>
#include <tbb/task_group.h>

#include <GLFW/glfw3.h>
#include <imgui.h>
#include <imgui_impl_glfw.h>
#include <imgui_impl_opengl3.h>
#include <stb_image_write.h>

#include <algorithm>
#include <array>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <memory>
#include <mutex>
#include <optional>
#include <set>
#include <unistd.h>

namespace patchwork::viewer {

namespace {

using cli::peak_rss_mb;
using cli::percentile;
using cli::JsonObject;
using cli::json_text;

using Clock = std::chrono::steady_clock;
using Streamer = TileStreamer<ViewerTile>;

// How far trees, hedgerows and sheep are drawn (level-0 tiles reach this far; the objects fade
// out over its last 30%). A 6 m tree is about 4 px tall there in a 720-line, 60° view.
constexpr double kObjectDistance = 1000.0;
// How far the sky's clouds are drawn: a 50 m cloud is about 2 px there; the detailed shapes
// serve the nearest kilometres.
constexpr double kCloudDistance = 15000.0, kCloudNear = 2500.0;

const char* const kDescription =
    "Opens the world. Controls: W A S D move, mouse with the right button held looks, Shift runs,\n"
    "Space / C up and down (fly), F toggles walk and fly, 1-4 view modes (final, normal, height,\n"
    "fields), 5 tiles coloured by level, G wireframe, Tab the panel, Esc quits. The world is drawn to\n"
    "the view distance as a level-of-detail quadtree whose tiles are within the pixel error on screen.\n"
    "Headless runs: --frames N quits after N frames, --autopilot flies a fixed path, --screenshot\n"
    "writes the last frame.\n";

std::string shader_dir(const char* argv0) {
    if (const char* env = std::getenv("PATCHWORK_SHADER_DIR")) return env;
    std::error_code ec;
    const auto exe = std::filesystem::canonical("/proc/self/exe", ec);
    if (!ec && std::filesystem::exists(exe.parent_path() / "shaders" / "world.vert")) return (exe.parent_path() / "shaders").string();
    (void)argv0;
    return PATCHWORK_SOURCE_DIR "/shaders";
}

struct Camera {
    glm::dvec3 eye{128.0, 60.0, 128.0};
    double yaw = 0.6, pitch = -0.25;  // radians
    bool walk = false;
    glm::vec3 forward() const {
        return glm::vec3(static_cast<float>(std::cos(pitch) * std::cos(yaw)), static_cast<float>(std::sin(pitch)),
                         static_cast<float>(std::cos(pitch) * std::sin(yaw)));
    }
};

double ground_at(const Terrain& terrain, const WorldParams& p, double x, double z) {
    return std::max(terrain.height_at_m(x, z), p.water.level_m);
}

// The baked cache the viewer reads (--cache), shared by the workers: one connection, guarded.
struct SharedCache {
    std::mutex lock;
    std::unique_ptr<TileCache> cache;
};

// The drawn tiles that touch tile k (along an edge or at a corner): probes just outside its
// sides at the quarter points (a finer neighbour covers half a side) and at its corners.
std::vector<TileKey> touching(TileKey k, const std::set<TileKey>& drawn) {
    const int64_t s = k.span();
    const TileCoord c = k.first_level0();
    const int64_t q1 = s / 4, q3 = (3 * s) / 4;
    const TileCoord probes[12] = {{c.x + q1, c.z - 1}, {c.x + q3, c.z - 1}, {c.x + q1, c.z + s}, {c.x + q3, c.z + s},
                                  {c.x - 1, c.z + q1}, {c.x - 1, c.z + q3}, {c.x + s, c.z + q1}, {c.x + s, c.z + q3},
                                  {c.x - 1, c.z - 1},  {c.x + s, c.z - 1},  {c.x - 1, c.z + s},  {c.x + s, c.z + s}};
    std::vector<TileKey> out;
    for (const TileCoord& p : probes)
        for (int level = 0; level <= kMaxLevel; ++level) {
            const TileKey a{level, TileKey::floor_shift(p.x, level), TileKey::floor_shift(p.z, level)};
            if (drawn.count(a)) {
                out.push_back(a);
                break;
            }
        }
    std::sort(out.begin(), out.end());
    out.erase(std::unique(out.begin(), out.end()), out.end());
    return out;
}

// The viewer streams the level-of-detail cut (update with an explicit list), so the radius
// options of StreamerOptions do not apply.
std::unique_ptr<Streamer> make_streamer(const WorldParams& params, std::shared_ptr<const Terrain> terrain,
                                        std::shared_ptr<SharedCache> cache) {
    StreamerOptions o;
    o.tile_size_m = params.tile.size_m;
    o.max_in_flight = 24;  // a far view is ~100-170 tiles: keep every worker busy between frames
    o.lru_tiles = 256;
    return std::make_unique<Streamer>(o, [terrain, cache](TileKey c) {
        // Read on the worker thread; a missing tile is built, a corrupt one reported and rebuilt.
        std::optional<std::vector<uint8_t>> row;
        if (cache && cache->cache) {
            std::lock_guard<std::mutex> guard(cache->lock);
            row = cache->cache->get(c);
        }
        Tile tile = load_or_build(row, *terrain, c, [](const std::string& m) { std::fprintf(stderr, "patchwork-viewer: %s\n", m.c_str()); });
        return std::make_shared<const ViewerTile>(pack_viewer_tile(std::move(tile)));
    });
}

int run(int argc, char** argv) {
    cli::CommandLine cl("patchwork-viewer", "", kDescription);
    int64_t frames = 0;
    bool autopilot = false, wireframe_arg = false, wait_for_tiles = false;
    int width = 1280, height = 720;
    int64_t radius_m = 30000, radius_alias_m = 30000;
    double pixel_error = 2.0, upload_ms_budget = 1.5;
    size_t budget_mb = 2;
    int pilot_speed_m = 14, pilot_height_m = 70, pilot_pitch_deg = -11;
    std::string mode_name = "final", screenshot, stats_json, cache_path;
    cl.integer("frames", frames, 1, 100000000, "N", "quit after N frames").default_text("");
    cl.flag("autopilot", autopilot, "fly a fixed path");
    cl.integer("autopilot-speed", pilot_speed_m, 1, 1000, "M", "the autopilot's speed, metres a frame");
    cl.integer("autopilot-height", pilot_height_m, 2, 10000, "M", "the autopilot's height over the ground, metres");
    cl.integer("autopilot-pitch", pilot_pitch_deg, -89, 89, "DEG", "the autopilot's pitch, degrees");
    cl.text("screenshot", screenshot, "FILE.png", "write the last frame");
    cl.text("stats-json", stats_json, "FILE", "write frame and streaming figures");
    cl.integer("width", width, 64, 8192, "W", "the window's width, pixels");
    cl.integer("height", height, 64, 8192, "H", "the window's height, pixels");
    cl.integer("view-distance", radius_m, 100, 1000000, "M", "how far the world is drawn, metres");
    cl.integer("radius", radius_alias_m, 100, 1000000, "M", "the older name of --view-distance").default_text("");
    cl.number("pixel-error", pixel_error, 0.2, 64.0, "PX", "the largest error of a tile on screen, pixels");
    cl.integer("upload-budget-mb", budget_mb, 1, 4096, "MB", "tile data uploaded per frame, at most");
    cl.number("upload-budget-ms", upload_ms_budget, 0.0, 1000.0, "MS",
              "GL time spent on uploads per frame, at most (the first tile of a frame always goes)");
    cl.choice("mode", mode_name, {"final", "normal", "height", "fields", "level"}, "the view");
    cl.flag("wireframe", wireframe_arg, "draw the wireframe");
    cl.text("cache", cache_path, "FILE", "read baked tiles (patchwork bake) instead of generating them; missing or corrupt ones are generated");
    cl.flag("wait-for-tiles", wait_for_tiles, "let the workers finish each frame's requests before the frame (reproducible headless runs)");
    cl.add_world_options();
    if (!cl.parse(std::vector<std::string>(argv + 1, argv + argc))) return 0;
    WorldParams params = cl.world();
    double radius = static_cast<double>(cl.given("view-distance") || !cl.given("radius") ? radius_m : radius_alias_m);
    const size_t budget = budget_mb << 20;
    const double pilot_speed = pilot_speed_m;    // m per frame
    const double pilot_height = pilot_height_m;  // m over the ground
    const double pilot_pitch = pilot_pitch_deg * 3.14159265358979 / 180.0;

    // Everything the command line names is checked before a window opens.
    const char* const mode_names[] = {"final", "normal", "height", "fields", "level"};
    render::ViewMode mode =
        static_cast<render::ViewMode>(std::find(std::begin(mode_names), std::end(mode_names), mode_name) - std::begin(mode_names));
    std::unique_ptr<TileCache> opened_cache;
    if (cl.given("cache")) opened_cache = std::make_unique<TileCache>(cache_path, params, TileCache::Mode::ReadOnly);

    if (!glfwInit()) throw Error("cannot initialise GLFW (is there a display? run under xvfb-run for headless use)");
    glfwWindowHint(GLFW_CONTEXT_VERSION_MAJOR, 4);
    glfwWindowHint(GLFW_CONTEXT_VERSION_MINOR, 5);
    glfwWindowHint(GLFW_OPENGL_PROFILE, GLFW_OPENGL_CORE_PROFILE);
    glfwWindowHint(GLFW_OPENGL_FORWARD_COMPAT, GLFW_TRUE);
    GLFWwindow* window = glfwCreateWindow(width, height, "Patchwork", nullptr, nullptr);
    if (!window) {
        glfwTerminate();
        throw Error("cannot open an OpenGL 4.5 core window");
    }
    glfwMakeContextCurrent(window);
    glfwSwapInterval(frames ? 0 : 1);

    IMGUI_CHECKVERSION();
    ImGui::CreateContext();
    ImGui::GetIO().IniFilename = nullptr;
    ImGui_ImplGlfw_InitForOpenGL(window, true);
    ImGui_ImplOpenGL3_Init("#version 330");

    int exit_code = 0;
    {
        render::Renderer renderer(shader_dir(argv[0]));
        auto terrain = std::make_shared<const Terrain>(params);
        auto cache = std::make_shared<SharedCache>();
        cache->cache = std::move(opened_cache);
        std::unique_ptr<Streamer> streamer = make_streamer(params, terrain, cache);
        Camera cam;
        cam.eye.y = ground_at(*terrain, params, cam.eye.x, cam.eye.z) + 80.0;
        bool wireframe = wireframe_arg, panel = !frames;
        std::vector<double> frame_ms, upload_ms, lod_ms;
        std::array<std::vector<double>, 3> upload_parts_ms;  // new tiles, stitched terrain, sky clouds
        size_t peak_resident = 0, max_backlog = 0;
        // Levels of detail: the wanted cut, what is drawn, the uploaded payloads, and for each
        // drawn tile the neighbours its uploaded terrain was stitched against.
        LodWorld lod = lod_world(*terrain);
        auto sky = std::make_unique<CloudSky>(params, kCloudDistance, kCloudNear);
        glm::dvec3 sky_eye(0.0), sky_dir(1.0, 0.0, 0.0);  // where the sky's instances were made
        bool sky_fresh = false;
        LodCut cut;
        bool have_cut = false;
        DrawnCut drawn;
        std::map<TileKey, std::shared_ptr<const ViewerTile>> uploaded;
        std::map<TileKey, std::vector<TileKey>> stitched_with;
        // Stitching runs on the workers: the main thread only sends the packed result. A job
        // carries the neighbours it was made for; a result whose neighbourhood has changed again
        // meanwhile is dropped (a newer job is on its way).
        struct Stitched {
            TileKey key;
            std::vector<TileKey> around;
            std::vector<PackedVertex> vertices;
            std::string error;  // the job threw: nothing to upload, ask again
        };
        std::vector<TileKey> around_of;                      // the drawn set now_around was made for
        std::map<TileKey, std::vector<TileKey>> now_around;  // each drawn tile's touching drawn tiles
        tbb::task_group stitch_workers;
        tbb::concurrent_queue<Stitched> stitched_done;
        std::map<TileKey, std::vector<TileKey>> stitch_pending;
        struct WaitOnExit {
            tbb::task_group& group;
            ~WaitOnExit() { group.wait(); }
        } wait_on_exit{stitch_workers};
        size_t max_triangles_drawn = 0, max_tiles_drawn = 0, max_cracks = 0;
        bool cut_complete = false;  // every tile of the last frame's cut was uploaded
        uint64_t failures_reported = 0;
        double view_distance_drawn = 0.0;
        std::map<int, size_t> tiles_per_level;
        double full_view_s = -1.0;  // when the first view was fully loaded
        size_t full_view_frame = 0;  // and at which frame: the flight's figures start there
        double distance = 0.0;
        const auto start = Clock::now();
        auto last = start;
        glm::dvec3 start_eye = cam.eye;
        // The panel's editable copy of the world and the image mode.
        WorldParams edit = params;
        char image_path[512] = "";
        float image_scale[3] = {1.0f, 80.0f, 1.0f};
        std::unique_ptr<TileMesh> image_mesh;
        std::string message;
        double last_x = 0, last_y = 0;

        for (int64_t frame = 0; !glfwWindowShouldClose(window) && (!frames || frame < frames); ++frame) {
            const auto now = Clock::now();
            const double dt = std::min(0.1, std::chrono::duration<double>(now - last).count());
            last = now;
            glfwPollEvents();
            glfwGetFramebufferSize(window, &width, &height);

            // Move the camera.
            const glm::dvec3 before = cam.eye;
            if (autopilot) {
                // A fixed path: pilot_speed metres a frame along a heading, riding pilot_height over the ground.
                const double heading = 0.35;
                cam.eye.x += pilot_speed * std::cos(heading);
                cam.eye.z += pilot_speed * std::sin(heading);
                const double target = ground_at(*terrain, params, cam.eye.x, cam.eye.z) + pilot_height;
                cam.eye.y = frame == 0 ? target : 0.9 * cam.eye.y + 0.1 * target;
                cam.yaw = heading;
                cam.pitch = pilot_pitch;
            } else if (!ImGui::GetIO().WantCaptureKeyboard) {
                const bool run_fast = glfwGetKey(window, GLFW_KEY_LEFT_SHIFT) == GLFW_PRESS;
                const double speed = (cam.walk ? 6.0 : 60.0) * (run_fast ? 5.0 : 1.0) * dt;
                const glm::dvec3 f(std::cos(cam.yaw), 0.0, std::sin(cam.yaw)), r(-std::sin(cam.yaw), 0.0, std::cos(cam.yaw));
                if (glfwGetKey(window, GLFW_KEY_W) == GLFW_PRESS) cam.eye += f * speed;
                if (glfwGetKey(window, GLFW_KEY_S) == GLFW_PRESS) cam.eye -= f * speed;
                if (glfwGetKey(window, GLFW_KEY_D) == GLFW_PRESS) cam.eye += r * speed;
                if (glfwGetKey(window, GLFW_KEY_A) == GLFW_PRESS) cam.eye -= r * speed;
                if (!cam.walk && glfwGetKey(window, GLFW_KEY_SPACE) == GLFW_PRESS) cam.eye.y += speed;
                if (!cam.walk && glfwGetKey(window, GLFW_KEY_C) == GLFW_PRESS) cam.eye.y -= speed;
                if (glfwGetKey(window, GLFW_KEY_ESCAPE) == GLFW_PRESS) glfwSetWindowShouldClose(window, 1);
                static bool f_was = false, g_was = false, tab_was = false;
                const bool f_now = glfwGetKey(window, GLFW_KEY_F) == GLFW_PRESS, g_now = glfwGetKey(window, GLFW_KEY_G) == GLFW_PRESS;
                const bool tab_now = glfwGetKey(window, GLFW_KEY_TAB) == GLFW_PRESS;
                if (f_now && !f_was) cam.walk = !cam.walk;
                if (g_now && !g_was) wireframe = !wireframe;
                if (tab_now && !tab_was) panel = !panel;
                f_was = f_now, g_was = g_now, tab_was = tab_now;
                for (int k = 0; k < 4; ++k)
                    if (glfwGetKey(window, GLFW_KEY_1 + k) == GLFW_PRESS) mode = static_cast<render::ViewMode>(k);
                if (glfwGetKey(window, GLFW_KEY_5) == GLFW_PRESS) mode = render::ViewMode::Level;
                double mx, my;
                glfwGetCursorPos(window, &mx, &my);
                if (glfwGetMouseButton(window, GLFW_MOUSE_BUTTON_RIGHT) == GLFW_PRESS && !ImGui::GetIO().WantCaptureMouse) {
                    cam.yaw += (mx - last_x) * 0.004;
                    cam.pitch = std::clamp(cam.pitch - (my - last_y) * 0.004, -1.5, 1.5);
                }
                last_x = mx, last_y = my;
                const double ground = ground_at(*terrain, params, cam.eye.x, cam.eye.z);
                if (cam.walk) cam.eye.y = ground + 1.7;
                else cam.eye.y = std::max(cam.eye.y, ground + 2.0);
            }
            distance += glm::length(glm::dvec2(cam.eye.x - before.x, cam.eye.z - before.z));

            // Stream the level-of-detail cut: request it, upload finished tiles within the
            // frame's byte budget, choose what to draw, stitch what changed (DESIGN.md §8).
            const glm::vec3 fwd = cam.forward();
            const auto lod0 = Clock::now();
            LodView lv;
            lv.camera = cam.eye;
            lv.direction = glm::dvec3(fwd);
            lv.fov_y_deg = render::View{}.fov_deg;  // the renderer's field of view
            lv.viewport_height_px = std::max(height, 1);
            lv.aspect = static_cast<double>(std::max(width, 1)) / std::max(height, 1);
            lv.pixel_error = pixel_error;
            lv.view_distance_m = radius;
            lv.full_detail_m = kObjectDistance;
            LodCut next = select_lod(lv, lod, have_cut ? &cut : nullptr);
            cut = std::move(next);
            have_cut = true;
            const std::vector<TileKey> wanted = cut.keys();
            // The cut's parents too, after it: stand-ins for tiles still being built, and the
            // tiles drawn_tiles rebalances a stand-in's neighbours with. Only once the last
            // frame's cut was all there: after a start or a jump the cut itself comes first.
            std::vector<TileKey> requests = wanted;
            if (cut_complete) {
                std::set<TileKey> parents;
                for (const TileKey& k : wanted)
                    if (k.level < kMaxLevel && parents.insert(k.parent()).second) requests.push_back(k.parent());
            }
            streamer->update(requests, drawn.tiles);
            // Reproducible runs (tests): let the workers finish each frame's requests first, so
            // what is loaded depends on the path only, not on how fast this machine is.
            if (wait_for_tiles) streamer->wait_idle();
            for (TileKey c : streamer->take_dropped()) renderer.drop(c), uploaded.erase(c), stitched_with.erase(c);
            const auto up0 = Clock::now();
            size_t sent = 0;
            Streamer::Finished f;
            // The budget is checked before each tile, so one tile larger than it still goes. While
            // part of the view has nothing to show at all (the start, a jump), four times more.
            // Time counts too: past upload_ms_budget of GL work the frame's uploads stop (the
            // first tile always goes, so loading never stalls). While part of the view is
            // empty there is nothing to keep smooth: four times the bytes and no time limit.
            const bool filling = drawn.holes > 0 || drawn.tiles.empty();
            const size_t frame_budget = filling ? 4 * budget : budget;
            const double time_budget_ms = filling ? 1e9 : upload_ms_budget;
            const auto spent_ms = [&] { return std::chrono::duration<double, std::milli>(Clock::now() - up0).count(); };
            while (sent < frame_budget && (sent == 0 || spent_ms() < time_budget_ms) && streamer->pop_finished(f)) {
                sent += renderer.upload(*f.payload);
                uploaded[f.key] = f.payload;
                stitched_with.erase(f.key);
            }
            const auto up1 = Clock::now();
            drawn = drawn_tiles(cut, [&](const TileKey& k) { return uploaded.count(k) > 0; });
            auto lod1 = up1;
            {
                // A tile's neighbourhood depends on the drawn set alone: work it out again only
                // when that set changes (most frames it does not).
                if (drawn.tiles != around_of) {
                    const std::set<TileKey> drawn_set(drawn.tiles.begin(), drawn.tiles.end());
                    now_around.clear();
                    for (const TileKey& k : drawn.tiles) now_around[k] = touching(k, drawn_set);
                    around_of = drawn.tiles;
                }
                for (const TileKey& k : drawn.tiles) {
                    const std::vector<TileKey>& around = now_around[k];
                    const auto done = stitched_with.find(k);
                    const auto pending = stitch_pending.find(k);
                    const bool current = done != stitched_with.end() && done->second == around;
                    const bool asked = pending != stitch_pending.end() && pending->second == around;
                    if (!current && !asked) {
                        std::vector<std::shared_ptr<const ViewerTile>> group{uploaded[k]};
                        for (const TileKey& a : around) group.push_back(uploaded[a]);
                        stitch_pending[k] = around;
                        stitch_workers.run([&stitched_done, &params, k, around, group = std::move(group)] {
                            try {
                                std::vector<const Tile*> tiles;
                                for (const auto& g : group) tiles.push_back(&g->tile);
                                std::vector<uint8_t> targets(tiles.size(), 0);
                                targets[0] = 1;
                                const std::vector<TileMesh> mesh = stitch_terrain(params, tiles, nullptr, targets);
                                stitched_done.push({k, around, pack_flat_vertices(mesh[0]), {}});
                            } catch (const std::exception& e) {
                                stitched_done.push({k, around, {}, e.what()});
                            }
                        });
                    }
                }
                if (wait_for_tiles) stitch_workers.wait();
                lod1 = Clock::now();
                // Stitched terrain shares the frame's upload budget; what does not fit waits.
                Stitched r;
                const auto stitch0 = Clock::now();
                const auto stitch_ms = [&] { return std::chrono::duration<double, std::milli>(Clock::now() - stitch0).count(); };
                while (sent < budget && stitch_ms() < 0.5 * upload_ms_budget && stitched_done.try_pop(r)) {
                    const auto p = stitch_pending.find(r.key);
                    if (p != stitch_pending.end() && p->second == r.around) stitch_pending.erase(p);
                    if (!r.error.empty()) {
                        std::fprintf(stderr, "patchwork-viewer: stitching %s: %s\n", describe(r.key).c_str(), r.error.c_str());
                        continue;
                    }
                    const auto a = now_around.find(r.key);
                    if (a == now_around.end() || a->second != r.around || !renderer.has(r.key)) continue;
                    sent += renderer.replace_terrain(r.key, r.vertices);
                    stitched_with[r.key] = std::move(r.around);
                }
            }
            // Main-thread time: GL uploads (new tiles and stitched terrain) apart from the level-of-
            // detail bookkeeping (selection, streamer update, drawn set, stitch jobs).
            // The sky's clouds in the view cone (half the diagonal field of view, plus a margin).
            const auto sky0 = Clock::now();
            {
                const double half_v = 0.5 * lv.fov_y_deg * 3.14159265358979 / 180.0;
                const double half_diag = std::atan(std::tan(half_v) * std::sqrt(1.0 + lv.aspect * lv.aspect)) + 0.1;
                // Refreshed when the camera has moved or turned enough to matter (the cone has a
                // margin), not every frame: the instance upload is a millisecond on llvmpipe.
                const bool moved = glm::length(cam.eye - sky_eye) > 20.0 || glm::dot(glm::normalize(lv.direction), sky_dir) < 0.9995 || !sky_fresh;
                if (moved) {
                    sky->update(cam.eye, lv.direction, std::cos(std::min(half_diag, 3.0)));
                    sent += renderer.set_sky_clouds(sky->near(), sky->far());
                    sky_eye = cam.eye, sky_dir = glm::normalize(lv.direction), sky_fresh = true;
                }
            }
            const auto ms = [](Clock::duration d) { return std::chrono::duration<double, std::milli>(d).count(); };
            upload_ms.push_back(ms(up1 - up0) + ms(Clock::now() - lod1));
            upload_parts_ms[0].push_back(ms(up1 - up0));
            upload_parts_ms[1].push_back(ms(sky0 - lod1));
            upload_parts_ms[2].push_back(ms(Clock::now() - sky0));
            lod_ms.push_back(ms(up0 - lod0) + ms(lod1 - up1));
            const StreamerStats st = streamer->stats();
            peak_resident = std::max(peak_resident, renderer.tile_count());
            if (frame > 0) max_backlog = std::max(max_backlog, st.in_flight + st.ready);
            cut_complete = !wanted.empty() && std::all_of(wanted.begin(), wanted.end(), [&](const TileKey& k) { return uploaded.count(k) > 0; });
            if (full_view_s < 0 && cut_complete)
                full_view_s = std::chrono::duration<double>(Clock::now() - start).count(), full_view_frame = upload_ms.size();
            tiles_per_level.clear();
            view_distance_drawn = 0.0;
            for (const TileKey& k : drawn.tiles) {
                ++tiles_per_level[k.level];
                // The farthest point of the tile's square from the camera, in x and z.
                const double s = params.tile.size_m * static_cast<double>(k.span());
                const double fx = std::max(std::abs(static_cast<double>(k.x) * s - cam.eye.x), std::abs(static_cast<double>(k.x + 1) * s - cam.eye.x));
                const double fz = std::max(std::abs(static_cast<double>(k.z) * s - cam.eye.z), std::abs(static_cast<double>(k.z + 1) * s - cam.eye.z));
                view_distance_drawn = std::max(view_distance_drawn, std::hypot(fx, fz));
            }
            max_tiles_drawn = std::max(max_tiles_drawn, drawn.tiles.size());
            // Drawn neighbours more than a level apart can crack (a parent standing in next to
            // a finer tile); the selection itself is balanced, so this counts stand-ins only.
            max_cracks = std::max(max_cracks, drawn.cracks);
            if (st.failed > failures_reported) {
                std::fprintf(stderr, "patchwork-viewer: %s\n", streamer->last_error().c_str());
                failures_reported = st.failed;
            }

            render::View v;
            v.eye = cam.eye;
            v.forward = fwd;
            v.width = width;
            v.height = height;
            v.mode = mode;
            v.wireframe = wireframe;
            v.time_s = static_cast<float>(std::chrono::duration<double>(now - start).count());
            v.fog_end_m = static_cast<float>(radius);
            const HeightRange hr = terrain->height_range();
            v.min_height_m = static_cast<float>(hr.min_m);
            v.max_height_m = static_cast<float>(hr.max_m);
            // Depth precision at 30 km: a near plane that grows with the height above ground.
            v.object_fade_end_m = static_cast<float>(kObjectDistance);
            v.cloud_fade_end_m = static_cast<float>(kCloudDistance);
            v.near_m = static_cast<float>(std::clamp(0.25 * (cam.eye.y - ground_at(*terrain, params, cam.eye.x, cam.eye.z)), 0.5, 50.0));
            max_triangles_drawn = std::max(max_triangles_drawn, renderer.draw(v, &drawn.tiles));

            ImGui_ImplOpenGL3_NewFrame();
            ImGui_ImplGlfw_NewFrame();
            ImGui::NewFrame();
            if (panel) {
                ImGui::SetNextWindowPos(ImVec2(10, 10), ImGuiCond_FirstUseEver);
                ImGui::Begin("Patchwork");
                ImGui::Text("%s mode at (%.0f, %.0f, %.0f)", cam.walk ? "walk" : "fly", cam.eye.x, cam.eye.y, cam.eye.z);
                const char* modes[] = {"final", "grey by normal", "grey by height", "field patchwork", "tiles by level"};
                int m = static_cast<int>(mode);
                if (ImGui::Combo("view", &m, modes, 5)) mode = static_cast<render::ViewMode>(m);
                ImGui::Checkbox("wireframe", &wireframe);
                float r = static_cast<float>(radius);
                if (ImGui::SliderFloat("view distance (m)", &r, 1000.0f, 100000.0f, "%.0f", ImGuiSliderFlags_Logarithmic)) radius = r;
                float pe = static_cast<float>(pixel_error);
                if (ImGui::SliderFloat("pixel error", &pe, 0.5f, 16.0f, "%.1f", ImGuiSliderFlags_Logarithmic)) pixel_error = pe;
                ImGui::Text("drawn: %zu tiles, levels", drawn.tiles.size());
                for (const auto& [level, count] : tiles_per_level) ImGui::SameLine(), ImGui::Text("L%d:%zu", level, count);
                ImGui::Separator();
                int seed = static_cast<int>(edit.seed);
                if (ImGui::InputInt("seed", &seed)) edit.seed = std::max(0, seed);
                float sx = static_cast<float>(edit.scale.x), sy = static_cast<float>(edit.scale.y), sz = static_cast<float>(edit.scale.z);
                ImGui::SliderFloat("X scale", &sx, 0.25f, 4.0f), ImGui::SliderFloat("Y scale", &sy, 0.25f, 4.0f), ImGui::SliderFloat("Z scale", &sz, 0.25f, 4.0f);
                edit.scale = {sx, sy, sz};
                int oct = static_cast<int>(edit.noise.octaves);
                if (ImGui::SliderInt("octaves", &oct, 1, 12)) edit.noise.octaves = oct;
                float wl = static_cast<float>(edit.noise.wavelength_m);
                if (ImGui::SliderFloat("wavelength (m)", &wl, 128.0f, 8192.0f)) edit.noise.wavelength_m = wl;
                float water = static_cast<float>(edit.water.level_m);
                if (ImGui::SliderFloat("water level (m)", &water, -20.0f, 60.0f)) edit.water.level_m = water;
                float cell = static_cast<float>(edit.fields.cell_size_m);
                if (ImGui::SliderFloat("field size (m)", &cell, 30.0f, 400.0f)) edit.fields.cell_size_m = cell;
                float err = static_cast<float>(edit.sampling.max_error * 1000.0);
                if (ImGui::SliderFloat("max error (1/1000)", &err, 0.1f, 5.0f)) edit.sampling.max_error = err / 1000.0;
                if (ImGui::Button("Generate")) {
                    try {
                        edit.validate();
                        streamer.reset();        // waits for its workers
                        stitch_workers.wait();   // stitch jobs read params: finish them first
                        stitched_done.clear();
                        params = edit;
                        renderer.clear();
                        uploaded.clear(), stitched_with.clear(), stitch_pending.clear(), drawn = {}, have_cut = false;
                        around_of.clear(), now_around.clear();
                        terrain = std::make_shared<const Terrain>(params);
                        lod = lod_world(*terrain);
                        sky = std::make_unique<CloudSky>(params, kCloudDistance, kCloudNear);
                        sky_fresh = false;
                        // A baked cache belongs to the world it was made for.
                        if (cache->cache && cache->cache->world_hash() != params_hash(params)) cache->cache.reset();
                        streamer = make_streamer(params, terrain, cache);
                        message.clear();
                    } catch (const Error& e) {
                        message = e.what();
                    }
                }
                ImGui::Separator();
                ImGui::InputText("image", image_path, sizeof image_path);
                ImGui::InputFloat3("image X/Y/Z scale", image_scale);
                if (ImGui::Button("Show image heightfield")) {
                    try {
                        const ImageHeightfield img = load_heightfield_image(image_path);
                        ColorMapper::Bands b;
                        b.min_height_m = 0.0, b.max_height_m = image_scale[1], b.water_level_m = 0.0;
                        b.beach_height_m = 0.02 * image_scale[1], b.snow_line_m = 0.75 * image_scale[1];
                        image_mesh = std::make_unique<TileMesh>(grid_mesh(img.width, img.height, img.values,
                                                                          {image_scale[0], image_scale[1], image_scale[2]},
                                                                          ColorMapper(ColorMode::Terrain, b)));
                        renderer.set_standalone(image_mesh.get());
                        cam.eye = {img.width * image_scale[0] * 0.5, image_scale[1] * 2.0 + 50.0, -img.height * image_scale[2] * 0.3};
                        cam.yaw = 1.57, cam.pitch = -0.5;
                        message.clear();
                    } catch (const Error& e) {
                        message = e.what();
                    }
                }
                ImGui::SameLine();
                if (ImGui::Button("Back to the world")) renderer.set_standalone(nullptr), image_mesh.reset();
                if (!message.empty()) ImGui::TextWrapped("%s", message.c_str());
                ImGui::Separator();
                ImGui::Text("tiles wanted %zu  resident %zu  in flight %zu  ready %zu", st.wanted, st.resident, st.in_flight, st.ready);
                ImGui::Text("generated %llu (%.1f/s)  dropped %llu  cancelled %llu", static_cast<unsigned long long>(st.generated), st.tiles_per_s,
                            static_cast<unsigned long long>(st.dropped), static_cast<unsigned long long>(st.cancelled));
                const size_t n = std::min<size_t>(frame_ms.size(), 180);
                const std::vector<double> recent(frame_ms.end() - static_cast<std::ptrdiff_t>(n), frame_ms.end());
                ImGui::Text("frame ms: median %.2f  p99 %.2f", percentile(recent, 0.5), percentile(recent, 0.99));
                ImGui::End();
            }
            ImGui::Render();
            ImGui_ImplOpenGL3_RenderDrawData(ImGui::GetDrawData());

            const bool last_frame = frames && frame + 1 == frames;
            if (last_frame && cl.given("screenshot")) {
                std::vector<unsigned char> px(static_cast<size_t>(width) * height * 3);
                glPixelStorei(GL_PACK_ALIGNMENT, 1);
                glReadBuffer(GL_BACK);
                glReadPixels(0, 0, width, height, GL_RGB, GL_UNSIGNED_BYTE, px.data());
                std::vector<unsigned char> flipped(px.size());
                for (int y = 0; y < height; ++y)
                    std::memcpy(&flipped[static_cast<size_t>(y) * width * 3], &px[static_cast<size_t>(height - 1 - y) * width * 3], static_cast<size_t>(width) * 3);
                const std::string& out = screenshot;
                const std::string tmp = out + ".tmp-" + std::to_string(::getpid());
                if (!stbi_write_png(tmp.c_str(), width, height, 3, flipped.data(), width * 3) || std::rename(tmp.c_str(), out.c_str()) != 0) {
                    std::remove(tmp.c_str());
                    std::fprintf(stderr, "patchwork-viewer: cannot write screenshot '%s'\n", out.c_str());
                    exit_code = 1;
                }
            }
            glfwSwapBuffers(window);
            frame_ms.push_back(std::chrono::duration<double, std::milli>(Clock::now() - now).count());
        }

        if (cl.given("stats-json")) {
            const std::string* path = &stats_json;
            const StreamerStats st = streamer->stats();
            // From the frame the whole view was first there on (-1: never).
            const auto flying = [&](const std::vector<double>& v, double q) {
                return full_view_frame < v.size()
                           ? percentile(std::vector<double>(v.begin() + static_cast<std::ptrdiff_t>(full_view_frame), v.end()), q)
                           : -1.0;
            };
            JsonObject j;
            j["frames"] = frame_ms.size();
            j["frame_ms_median"] = percentile(frame_ms, 0.5), j["frame_ms_p99"] = percentile(frame_ms, 0.99);
            j["upload_ms_p99"] = percentile(upload_ms, 0.99), j["upload_ms_p99_flying"] = flying(upload_ms, 0.99);
            j["frame_ms_median_flying"] = flying(frame_ms, 0.5), j["frame_ms_p99_flying"] = flying(frame_ms, 0.99);
            j["upload_tiles_ms_p99"] = percentile(upload_parts_ms[0], 0.99);
            j["upload_stitched_ms_p99"] = percentile(upload_parts_ms[1], 0.99);
            j["upload_clouds_ms_p99"] = percentile(upload_parts_ms[2], 0.99);
            j["lod_ms_median"] = percentile(lod_ms, 0.5), j["lod_ms_p99"] = percentile(lod_ms, 0.99);
            j["tiles_generated"] = st.generated, j["tiles_dropped"] = st.dropped;
            j["tiles_from_cache"] = st.from_cache, j["tiles_cancelled"] = st.cancelled;
            j["peak_tiles_resident"] = peak_resident, j["peak_rss_mb"] = peak_rss_mb();
            j["distance_m"] = distance, j["seconds"] = std::chrono::duration<double>(Clock::now() - start).count();
            j["time_to_full_view_s"] = full_view_s, j["max_backlog_tiles"] = max_backlog;
            j["view_distance_m"] = view_distance_drawn, j["triangles_drawn"] = max_triangles_drawn;
            j["tiles_drawn"] = max_tiles_drawn, j["seam_cracks_max"] = max_cracks;
            j["tiles_failed"] = st.failed;
            JsonObject per_level = JsonObject::object();
            for (const auto& [level, count] : tiles_per_level) per_level[std::to_string(level)] = count;
            j["tiles_per_level"] = per_level;
            j["start"] = {start_eye.x, start_eye.z};
            std::ofstream out(*path + ".tmp");
            out << json_text(j) << "\n";
            out.close();
            if (!out || std::rename((*path + ".tmp").c_str(), path->c_str()) != 0) {
                std::fprintf(stderr, "patchwork-viewer: cannot write '%s'\n", path->c_str());
                exit_code = 1;
            }
        }
    }
    ImGui_ImplOpenGL3_Shutdown();
    ImGui_ImplGlfw_Shutdown();
    ImGui::DestroyContext();
    glfwDestroyWindow(window);
    glfwTerminate();
    return exit_code;
}

} // namespace
} // namespace patchwork::viewer

int main(int argc, char** argv) {
    scalable_allocation_mode(TBBMALLOC_USE_HUGE_PAGES, 1);  // as in main.cpp: fresh memory is slow to touch
    try {
        return patchwork::viewer::run(argc, argv);
    } catch (const patchwork::cli::UsageError& e) {
        std::fprintf(stderr, "patchwork-viewer: %s\n%s(try 'patchwork-viewer --help')\n", e.what(), e.usage().c_str());
        return 2;
    } catch (const std::exception& e) {
        std::fprintf(stderr, "patchwork-viewer: error: %s\n", e.what());
        return 1;
    }
}
