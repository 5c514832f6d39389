// patchwork render: the world from a camera, to PNG, without a window.
#include "cli/option_values.hpp"
#include "app/commands.hpp"
#include "cli/progress_bar.hpp"
#include "lod/stitched_view.hpp"

#include "patchwork/region.hpp"
#include "pathtrace/scene_render.hpp"

#include <stb_image_write.h>

#include <charconv>
#include <cmath>
#include <chrono>
#include <cstdio>
#include <memory>
#include <optional>
#include <unistd.h>

namespace patchwork::cli {


int run_render(const std::vector<std::string>& argv) {
    CommandLine cl("patchwork", "render",
                   "Renders the world headlessly on the CPU (Embree): grey by normal (steep dark), grey by height (high\n"
                   "white), flat shading, the simplified mesh's wireframe, the field patchwork, trees or sheep\n"
                   "highlighted, the final colours with sun shadows, or a path-traced image. The camera is in metres\n"
                   "from the region's minimum corner; by default a view across the region. With --camera and no\n"
                   "--region, the world to the horizon: the level-of-detail cut for that camera, stitched as the viewer\n"
                   "draws it, camera in world metres. The haze ends at the view distance (or the region's far corner).\n");
    RenderOptions opt;
    std::string out;
    glm::ivec2 size(opt.width, opt.height);
    TileRegion region{-4, 4, -4, 4};
    std::optional<glm::dvec3> camera_arg, look_at_arg;
    int fov = 0;
    double view_distance = 30000.0, pixel_error = 1.0;
    bool above_ground = false;
    cl.text("out", out, "FILE.png", "the image to write").required();
    opt.mode = RenderMode::Final;
    cl.value("mode", opt.mode, parsed_by("mode", parse_render_mode), "normal|height|flat|wire|fields|trees|sheep|final|pathtrace", "what to draw", "final");
    cl.value("size", size, parse_size, "WxH", "the image's size in pixels, each 8 .. 8192", "960x540");
    cl.value("camera", camera_arg, [](const std::string& t) { return std::optional(parse_vec3("camera", t)); }, "X,Y,Z",
             "the camera's position, metres");
    cl.value("look-at", look_at_arg, [](const std::string& t) { return std::optional(parse_vec3("look-at", t)); }, "X,Y,Z",
             "the point the camera looks at, metres");
    cl.flag("above-ground", above_ground, "the Y of --camera and --look-at counts from the ground below them");
    cl.integer("fov", fov, 5, 170, "DEG", "the vertical field of view, degrees").default_text("55");
    cl.value("region", region, [](const std::string& t) { return parse_region_option("region", t); }, "X0:X1,Z0:Z1",
             "the level-0 tiles X0..X1 x Z0..Z1, inclusive", "-4:4,-4:4");
    cl.integer("spp", opt.spp, 1, 100000, "N", "path tracing: samples per pixel");
    cl.integer("bounces", opt.max_bounces, 0, 16, "N", "path tracing: bounces");
    cl.number("view-distance", view_distance, 0.0, 1e7, "M", "far views: how far the world is drawn, metres");
    cl.number("pixel-error", pixel_error, 0.0, 1000.0, "PX", "far views: the largest error of a tile on screen, pixels");
    cl.add_world_options();
    if (!cl.parse(argv)) return 0;
    opt.width = size.x, opt.height = size.y;
    // A bound on the work one command line can ask for: 2^30 path-traced samples take minutes
    // here, not days.
    constexpr uint64_t kMaxSamples = uint64_t{1} << 30;
    if (opt.mode == RenderMode::Pathtrace &&
        static_cast<uint64_t>(opt.width) * static_cast<uint64_t>(opt.height) * static_cast<uint64_t>(opt.spp) > kMaxSamples)
        throw UsageError("--spp " + std::to_string(opt.spp) + " at " + std::to_string(opt.width) + "x" + std::to_string(opt.height) +
                         ": more than 2^30 samples in all");
    check_output_file("out", out);
    // Without --region, a --camera sees the world to the horizon: the level-of-detail cut for
    // it (the viewer's selection), stitched, coordinates in world metres.
    const bool far_view = !cl.given("region") && cl.given("camera");
    if (!far_view)
        for (const char* far_only : {"view-distance", "pixel-error"})
            if (cl.given(far_only)) throw UsageError(std::string("--") + far_only + " applies to far views only (--camera without --region)");
    constexpr size_t kMaxRenderTiles = 1024;
    if (!far_view && region.tile_count() > kMaxRenderTiles)
        throw Error("region has " + std::to_string(region.tile_count()) + " tiles; render takes at most " + std::to_string(kMaxRenderTiles));
    const WorldParams params = cl.world();
    const Terrain terrain(params);

    const auto start = std::chrono::steady_clock::now();
    // --above-ground: the Y of --camera and --look-at counts from the ground below them. The
    // frame is the region's minimum corner, or the world's origin for a far view.
    const glm::dvec3 frame = far_view ? glm::dvec3(0.0)
                                      : glm::dvec3(static_cast<double>(region.x0) * params.tile.size_m, 0.0,
                                                   static_cast<double>(region.z0) * params.tile.size_m);
    const auto ground = [&](const glm::dvec3& p) {
        if (!above_ground) return p;
        const double h = std::max(params.water.level_m, terrain.height_at_m(p.x + frame.x, p.z + frame.z));
        return glm::dvec3(p.x, p.y + h, p.z);
    };
    std::vector<Tile> tiles;
    std::unique_ptr<RenderScene> scene_ptr;
    RenderCamera cam;
    if (far_view) {
        const glm::dvec3 eye = *camera_arg;
        check_in_world("camera", eye, params.tile.size_m);
        cam.eye = ground(eye);
        if (look_at_arg) {
            const glm::dvec3 at = *look_at_arg;
            check_in_world("look-at", at, params.tile.size_m);
            cam.look_at = ground(at);
        } else {
            cam.look_at = cam.eye + glm::dvec3(1.0, -0.1, 0.0);
        }
        if (cl.given("fov")) cam.fov_deg = static_cast<double>(fov);
        LodView view;
        view.camera = cam.eye;
        view.direction = cam.look_at - cam.eye;
        if (!(glm::length(view.direction) > 0.0)) throw UsageError("--look-at must differ from --camera");
        view.fov_y_deg = cam.fov_deg;
        view.viewport_height_px = opt.height;
        view.aspect = static_cast<double>(opt.width) / opt.height;
        view.pixel_error = pixel_error;
        view.view_distance_m = view_distance;
        StitchedView sv = build_stitched_view(params, terrain, view, kMaxRenderTiles, "render takes", 0);
        tiles = std::move(sv.tiles);
        const std::vector<TileMesh> drawn = std::move(sv.drawn);
        // The scene's origin is the camera's x, z: floats stay precise anywhere in the world.
        const glm::dvec3 origin(cam.eye.x, 0.0, cam.eye.z);
        scene_ptr = std::make_unique<RenderScene>(tiles, drawn, origin);
        cam.eye -= origin, cam.look_at -= origin;
        opt.haze_end_m = view_distance;
    } else {
        tiles = build_tiles(params, region.coords(), 0);
        scene_ptr = std::make_unique<RenderScene>(tiles, region);
        cam = scene_ptr->default_camera();
        if (camera_arg) cam.eye = ground(*camera_arg);
        if (look_at_arg) cam.look_at = ground(*look_at_arg);
        if (cl.given("fov")) cam.fov_deg = static_cast<double>(fov);
        if (!(glm::length(cam.look_at - cam.eye) > 0.0)) throw UsageError("--look-at must differ from --camera");
    }
    const RenderScene& scene = *scene_ptr;
    RenderImage img;
    {
        ProgressBar bar("render", {});
        opt.progress = [&](double done) { bar.update(static_cast<uint64_t>(std::lround(done * 1000.0)), 1000); };
        img = scene.render(cam, opt);
    }
    const std::string tmp = out + ".tmp-" + std::to_string(::getpid()) + ".png";
    if (!stbi_write_png(tmp.c_str(), img.width, img.height, 3, img.rgb.data(), img.width * 3) || std::rename(tmp.c_str(), out.c_str()) != 0) {
        std::remove(tmp.c_str());
        throw Error("cannot write '" + out + "'");
    }
    const double s = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
    std::printf("rendered %dx%d (%zu triangles, %llu tiles)%s in %.1f s to %s\n", img.width, img.height, scene.triangle_count(),
                static_cast<unsigned long long>(tiles.size()),
                opt.mode == RenderMode::Pathtrace ? (" at " + std::to_string(opt.spp) + " spp").c_str() : "", s, out.c_str());
    return 0;
}

} // namespace patchwork::cli
