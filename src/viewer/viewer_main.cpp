// patchwork-viewer: walk an endless landscape. Tiles stream in ahead of the camera and out
// behind it on worker threads; the main thread handles input, uploads finished tiles within a
// per-frame byte budget, and renders. `--frames N --autopilot` flies a fixed path headlessly
// (under Xvfb for tests) and can write a screenshot and a stats file.
//
// The parts, each in its own file: viewer_options (the command line), window and imgui_layer
// (GLFW, OpenGL and Dear ImGui, made and destroyed in pairs), input and camera (keys and mouse,
// fly and walk, the autopilot), viewer_world (the per-frame level-of-detail update), panel, and
// frame_stats and screenshot (what a headless run writes). This file owns their order.
#include "viewer/camera.hpp"
#include "viewer/frame_stats.hpp"
#include "viewer/imgui_layer.hpp"
#include "viewer/input.hpp"
#include "viewer/panel.hpp"
#include "viewer/screenshot.hpp"
#include "viewer/viewer_options.hpp"
#include "viewer/viewer_world.hpp"
#include "viewer/window.hpp"

#include "cli/command_line.hpp"
#include "render/renderer.hpp"

#include <tbb/scalable_allocator.h>

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <filesystem>

namespace patchwork::viewer {

namespace {

using Clock = std::chrono::steady_clock;

double seconds(Clock::duration d) { return std::chrono::duration<double>(d).count(); }

std::string shader_dir() {
    if (const char* env = std::getenv("PATCHWORK_SHADER_DIR")) return env;
    std::error_code ec;
    const auto exe = std::filesystem::canonical("/proc/self/exe", ec);
    if (!ec && std::filesystem::exists(exe.parent_path() / "shaders" / "world.vert")) return (exe.parent_path() / "shaders").string();
    return PATCHWORK_SOURCE_DIR "/shaders";
}

// One run of the viewer: the window's frames until it closes or --frames are done.
class Flight {
public:
    Flight(const ViewerOptions& o, Window& window, ImGuiLayer& gui, render::Renderer& renderer, ViewerWorld& world)
        : o_(o), window_(window), gui_(gui), renderer_(renderer), world_(world), camera_(start_camera(world.terrain())),
          view_{o.mode, o.wireframe, o.view_distance_m, o.pixel_error}, panel_(o.world, !o.frames), stats_(camera_.eye) {}

    void run() {
        const auto start = start_ = Clock::now();
        auto last = start;
        for (int64_t frame = 0; !window_.should_close() && (!o_.frames || frame < o_.frames); ++frame) {
            const auto now = Clock::now();
            const double dt = std::min(0.1, seconds(now - last));
            last = now;
            window_.poll_events();
            window_.framebuffer_size(width_, height_);
            move(frame, dt);
            draw(seconds(now - start));
            if (o_.frames && frame + 1 == o_.frames && !o_.screenshot.empty())
                write_screenshot(o_.screenshot, width_, height_, renderer_.read_pixels(width_, height_));
            window_.swap_buffers();
            stats_.add_frame_ms(std::chrono::duration<double, std::milli>(Clock::now() - now).count());
            if (!o_.stats_json.empty() && seconds(now - start) >= next_memory_sample_s_) {
                stats_.add_memory_sample(seconds(now - start), renderer_.buffer_bytes(), world_.uploaded_tile_bytes(), renderer_.tile_count());
                next_memory_sample_s_ += FrameStats::kMemorySampleSeconds;
            }
        }
        if (!o_.stats_json.empty()) stats_.write_json(o_.stats_json, world_.stats(), seconds(Clock::now() - start));
    }

private:
    // The camera starts 80 m above the ground at the world's start point.
    static Camera start_camera(const Terrain& terrain) {
        Camera c;
        c.eye.y = ground_at(terrain, c.eye.x, c.eye.z) + 80.0;
        return c;
    }

    void move(int64_t frame, double dt) {
        const glm::dvec3 before = camera_.eye;
        if (o_.autopilot) {
            fly_autopilot(camera_, o_.pilot, world_.terrain(), frame);
        } else {
            const InputFrame in = input_.poll(window_.handle(), !gui_.wants_keyboard(), !gui_.wants_mouse());
            if (in.quit) window_.request_close();
            if (in.toggle_wireframe) view_.wireframe = !view_.wireframe;
            if (in.toggle_panel) panel_.toggle();
            if (in.mode) view_.mode = *in.mode;
            if (!gui_.wants_keyboard()) move_by_input(camera_, in, dt, world_.terrain());
        }
        stats_.add_move(before, camera_.eye);
    }

    // Streams the level-of-detail cut for the camera (DESIGN.md §8), draws it and the panel.
    void draw(double time_s) {
        FrameRequest r;
        r.camera = camera_;
        r.width = width_, r.height = height_;
        r.pixel_error = view_.pixel_error;
        r.view_distance_m = view_.view_distance_m;
        r.upload_budget_bytes = o_.upload_budget_bytes;
        r.upload_budget_ms = o_.upload_budget_ms;
        r.wait_for_tiles = o_.wait_for_tiles;
        const FrameTimes times = world_.update(r, renderer_);
        stats_.add_streaming(times, world_.drawn(), world_.stats(), renderer_.tile_count(), world_.cut_complete(), camera_.eye,
                             world_.params().tile.size_m, seconds(Clock::now() - start_));
        if (const std::optional<std::string> failure = world_.new_failure()) std::fprintf(stderr, "patchwork-viewer: %s\n", failure->c_str());

        render::View v;
        v.eye = camera_.eye;
        v.forward = camera_.forward();
        v.width = width_, v.height = height_;
        v.mode = view_.mode;
        v.wireframe = view_.wireframe;
        v.time_s = static_cast<float>(time_s);
        v.fog_end_m = static_cast<float>(view_.view_distance_m);
        const HeightRange hr = world_.terrain().height_range();
        v.min_height_m = static_cast<float>(hr.min_m);
        v.max_height_m = static_cast<float>(hr.max_m);
        v.object_fade_end_m = static_cast<float>(kObjectDistance);
        v.cloud_fade_end_m = static_cast<float>(kCloudDistance);
        // Depth precision at 30 km: a near plane that grows with the height above ground.
        v.near_m = static_cast<float>(std::clamp(0.25 * (camera_.eye.y - ground_at(world_.terrain(), camera_.eye.x, camera_.eye.z)), 0.5, 50.0));
        stats_.add_drawn_triangles(renderer_.draw(v, &world_.drawn().tiles));

        gui_.begin_frame();
        panel_.draw(camera_, view_, world_, renderer_, stats_);
        gui_.end_frame();
    }

    const ViewerOptions& o_;
    Window& window_;
    ImGuiLayer& gui_;
    render::Renderer& renderer_;
    ViewerWorld& world_;
    Clock::time_point start_;
    Camera camera_;
    ViewSettings view_;
    Panel panel_;
    Input input_;
    FrameStats stats_;
    double next_memory_sample_s_ = 0.0;
    int width_ = 0, height_ = 0;
};

int run(int argc, char** argv) {
    const std::optional<ViewerOptions> options = parse_viewer_options(argc, argv);
    if (!options) return 0;
    // Everything the command line names (the world, the cache) is checked before a window opens.
    ViewerWorld world(options->world, options->cache_path);
    Window window(options->width, options->height, /*vsync=*/!options->frames);
    ImGuiLayer gui(window.handle());
    render::Renderer renderer(shader_dir());
    Flight(*options, window, gui, renderer, world).run();
    return 0;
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
