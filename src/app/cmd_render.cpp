// patchwork render: the world from a camera, to PNG, without a window.
#include "cli_args.hpp"
#include "commands.hpp"

#include "patchwork/region.hpp"
#include "patchwork/scene_render.hpp"

#include <stb_image_write.h>

#include <charconv>
#include <cmath>
#include <chrono>
#include <cstdio>
#include <unistd.h>

namespace patchwork::cli {


int run_render(const std::vector<std::string>& argv) {
    const Args args("render", argv,
                    {{"mode"}, {"out"}, {"size"}, {"camera"}, {"look-at"}, {"fov"}, {"region"}, {"spp"}, {"bounces"},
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
    const TileRegion region = parse_region(args.get("region").value_or("-4:4,-4:4"));
    if (region.tile_count() > 1024) throw Error("region has " + std::to_string(region.tile_count()) + " tiles; render takes at most 1024");
    const WorldParams params = args.world();

    const auto start = std::chrono::steady_clock::now();
    TileBuildOptions bo;
    bo.measure_error = false;
    const std::vector<Tile> tiles = build_tiles(params, region.coords(), 0, bo);
    const RenderScene scene(tiles, region);
    RenderCamera cam = scene.default_camera();
    // With --above-ground, the Y of --camera and --look-at counts from the ground below them.
    const Terrain terrain(params);
    const auto ground = [&](const glm::dvec3& p) {
        if (!args.has("above-ground")) return p;
        const double s = params.sample_spacing_m();
        const double gx = p.x / s + static_cast<double>(region.x0 * (params.tile.samples - 1));
        const double gz = p.z / s + static_cast<double>(region.z0 * (params.tile.samples - 1));
        const double fx = std::floor(gx), fz = std::floor(gz);
        const double h = std::max(params.water.level_m, terrain.height_at({static_cast<int64_t>(fx), static_cast<int64_t>(fz), gx - fx, gz - fz}));
        return glm::dvec3(p.x, p.y + h, p.z);
    };
    if (auto c = args.get("camera")) cam.eye = ground(parse_vec3("camera", *c));
    if (auto l = args.get("look-at")) cam.look_at = ground(parse_vec3("look-at", *l));
    if (auto f = args.get_int("fov", 5, 170)) cam.fov_deg = static_cast<double>(*f);
    const bool tty = ::isatty(STDERR_FILENO);
    opt.progress = [&](double done) {
        if (tty) std::fprintf(stderr, "\rrender: [%-30.*s] %3.0f%%", static_cast<int>(done * 30), "##############################", 100.0 * done);
    };
    const RenderImage img = scene.render(cam, opt);
    if (tty) std::fprintf(stderr, "\n");
    const std::string tmp = out + ".tmp-" + std::to_string(::getpid()) + ".png";
    if (!stbi_write_png(tmp.c_str(), img.width, img.height, 3, img.rgb.data(), img.width * 3) || std::rename(tmp.c_str(), out.c_str()) != 0) {
        std::remove(tmp.c_str());
        throw Error("cannot write '" + out + "'");
    }
    const double s = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
    std::printf("rendered %dx%d (%zu triangles, %llu tiles)%s in %.1f s to %s\n", img.width, img.height, scene.triangle_count(),
                static_cast<unsigned long long>(region.tile_count()),
                opt.mode == RenderMode::Pathtrace ? (" at " + std::to_string(opt.spp) + " spp").c_str() : "", s, out.c_str());
    return 0;
}

} // namespace patchwork::cli
