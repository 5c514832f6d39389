// patchwork render: the world from a camera, to PNG, without a window.
#include "cli_args.hpp"
#include "commands.hpp"
#include "progress_bar.hpp"
#include "stitched_view.hpp"

#include "patchwork/region.hpp"
#include "patchwork/scene_render.hpp"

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
    const Args args("render", argv,
                    {{"mode"}, {"out"}, {"size"}, {"camera"}, {"look-at"}, {"fov"}, {"region"}, {"spp"}, {"bounces"}, {"view-distance"}, {"pixel-error"},
                     {"above-ground", false}});
    RenderOptions opt;
    opt.mode = args.has("mode") ? [&] {
        try {
            return parse_render_mode(*args.get("mode"));
        } catch (const Error& e) {
            throw UsageError(std::string("--mode: ") + e.what());
        }
    }() : RenderMode::Final;
    const std::string out = args.required("out");
    if (auto s = args.get("size")) {
        const glm::ivec2 size = parse_size(*s);
        opt.width = size.x, opt.height = size.y;
    }
    opt.spp = static_cast<int>(args.get_int("spp", 1, 100000).value_or(16));
    opt.max_bounces = static_cast<int>(args.get_int("bounces", 0, 16).value_or(3));
    const std::optional<int64_t> fov = args.get_int("fov", 5, 170);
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
    const bool far_view = !args.has("region") && args.has("camera");
    if (!far_view)
        for (const char* far_only : {"view-distance", "pixel-error"})
            if (args.has(far_only)) throw UsageError(std::string("--") + far_only + " applies to far views only (--camera without --region)");
    const TileRegion region = parse_region_option("region", args.get("region").value_or("-4:4,-4:4"));
    constexpr size_t kMaxRenderTiles = 1024;
    if (!far_view && region.tile_count() > kMaxRenderTiles)
        throw Error("region has " + std::to_string(region.tile_count()) + " tiles; render takes at most " + std::to_string(kMaxRenderTiles));
    const WorldParams params = args.world();
    const Terrain terrain(params);
    const double view_distance = args.get_number("view-distance", 0.0, 1e7).value_or(30000.0);
    const double pixel_error = args.get_number("pixel-error", 0.0, 1000.0).value_or(1.0);

    const auto start = std::chrono::steady_clock::now();
    TileBuildOptions bo;
    bo.measure_error = false;
    // --above-ground: the Y of --camera and --look-at counts from the ground below them. The
    // frame is the region's minimum corner, or the world's origin for a far view.
    const glm::dvec3 frame = far_view ? glm::dvec3(0.0)
                                      : glm::dvec3(static_cast<double>(region.x0) * params.tile.size_m, 0.0,
                                                   static_cast<double>(region.z0) * params.tile.size_m);
    const auto ground = [&](const glm::dvec3& p) {
        if (!args.has("above-ground")) return p;
        const double sp = params.sample_spacing_m();
        const double gx = (p.x + frame.x) / sp, gz = (p.z + frame.z) / sp;
        const double fx = std::floor(gx), fz = std::floor(gz);
        const double h = std::max(params.water.level_m, terrain.height_at({static_cast<int64_t>(fx), static_cast<int64_t>(fz), gx - fx, gz - fz}));
        return glm::dvec3(p.x, p.y + h, p.z);
    };
    // The camera options are parsed before any tile is built.
    const std::optional<glm::dvec3> camera_arg =
        args.has("camera") ? std::optional<glm::dvec3>(parse_vec3("camera", *args.get("camera"))) : std::nullopt;
    const std::optional<glm::dvec3> look_at_arg =
        args.has("look-at") ? std::optional<glm::dvec3>(parse_vec3("look-at", *args.get("look-at"))) : std::nullopt;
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
        if (fov) cam.fov_deg = static_cast<double>(*fov);
        LodView view;
        view.camera = cam.eye;
        view.direction = cam.look_at - cam.eye;
        if (!(glm::length(view.direction) > 0.0)) throw UsageError("--look-at must differ from --camera");
        view.fov_y_deg = cam.fov_deg;
        view.viewport_height_px = opt.height;
        view.aspect = static_cast<double>(opt.width) / opt.height;
        view.pixel_error = pixel_error;
        view.view_distance_m = view_distance;
        StitchedView sv = build_stitched_view(params, terrain, view, kMaxRenderTiles, "render takes", 0, bo);
        tiles = std::move(sv.tiles);
        const std::vector<TileMesh> drawn = std::move(sv.drawn);
        // The scene's origin is the camera's x, z: floats stay precise anywhere in the world.
        const glm::dvec3 origin(cam.eye.x, 0.0, cam.eye.z);
        scene_ptr = std::make_unique<RenderScene>(tiles, drawn, origin);
        cam.eye -= origin, cam.look_at -= origin;
        opt.haze_end_m = view_distance;
    } else {
        tiles = build_tiles(params, region.coords(), 0, bo);
        scene_ptr = std::make_unique<RenderScene>(tiles, region);
        cam = scene_ptr->default_camera();
        if (camera_arg) cam.eye = ground(*camera_arg);
        if (look_at_arg) cam.look_at = ground(*look_at_arg);
        if (fov) cam.fov_deg = static_cast<double>(*fov);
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
