// patchwork tile: build one tile and report its figures.
#include "cli/command_line.hpp"
#include "app/commands.hpp"
#include "cli/json_output.hpp"

#include "patchwork/build_tile.hpp"
#include "patchwork/hash.hpp"

#include <cinttypes>
#include <cstdio>

namespace patchwork::cli {

int run_tile(const std::vector<std::string>& argv) {
    CommandLine cl("patchwork", "tile",
                   "Builds one tile and prints vertices, triangles, border vertices, the mesh's max and RMS vertical\n"
                   "error against every grid sample (metres and fraction of the tile's height range), per-stage\n"
                   "milliseconds and the content hash.\n");
    // Tile coordinates times 2^level times (samples - 1) must fit in int64 global sample indices:
    // the range of --x and --z narrows with --level (checked again below).
    int64_t tx = 0, tz = 0;
    int level = 0;
    bool json = false;
    cl.integer("x", tx, -max_tile_coord(0), max_tile_coord(0), "TX", "tile column, in level-L tiles").required().default_text("");
    cl.integer("z", tz, -max_tile_coord(0), max_tile_coord(0), "TZ", "tile row, in level-L tiles").required().default_text("");
    cl.integer("level", level, 0, kMaxLevel, "L", "level of detail: a level-L tile spans 2^L x 2^L level-0 tiles");
    cl.flag("json", json, "print one JSON object instead of the table");
    cl.add_world_options();
    if (!cl.parse(argv)) return 0;
    const int64_t limit = max_tile_coord(level);
    CommandLine::check_integer("x", tx, -limit, limit);
    CommandLine::check_integer("z", tz, -limit, limit);
    const WorldParams params = cl.world();

    BuildContext ctx;
    ctx.timing = true;
    ctx.log = [](std::string_view message) { std::fprintf(stderr, "patchwork tile: %.*s\n", static_cast<int>(message.size()), message.data()); };
    const Terrain terrain(params);
    TileBuildOptions options;
    options.measure_error = true;  // the figures this command prints
    const Tile tile = build_tile(terrain, TileKey{level, tx, tz}, ctx, options);
    const TileStats& s = tile.stats;
    const double range = s.height_max_m - s.height_min_m;
    const double max_frac = range > 0.0 ? s.max_error_m / range : 0.0;
    const double rms_frac = range > 0.0 ? s.rms_error_m / range : 0.0;
    double total = 0.0;
    for (double ms : s.stage_ms) total += ms;
    const uint64_t hash = tile.content_hash();

    if (json) {
        JsonObject j;
        j["level"] = level, j["x"] = tx, j["z"] = tz;
        j["vertices"] = s.vertices, j["triangles"] = s.triangles, j["border_vertices"] = s.border_vertices;
        j["water_triangles"] = s.water_triangles;
        j["max_error_m"] = significant(s.max_error_m, 6), j["rms_error_m"] = significant(s.rms_error_m, 6);
        j["max_error_frac"] = significant(max_frac, 6), j["rms_error_frac"] = significant(rms_frac, 6);
        j["height_min_m"] = significant(s.height_min_m, 6), j["height_max_m"] = significant(s.height_max_m, 6);
        j["max_error_bound_m"] = significant(s.max_error_bound_m, 6);
        j["budget_reached"] = s.budget_reached;
        j["fields"] = s.fields, j["hedgerow_trees"] = s.hedgerow_trees, j["trees"] = s.trees;
        j["sheep"] = s.sheep, j["clouds"] = s.clouds;
        JsonObject stages = JsonObject::object();
        for (int k = 0; k < kStageCount; ++k) stages[stage_name(static_cast<Stage>(k))] = decimals(s.stage_ms[k], 4);
        j["stage_ms"] = stages;
        j["total_ms"] = decimals(total, 4);
        j["hash"] = hash_hex(hash);
        print_json(j);
        return 0;
    }
    std::printf("%s  world %016" PRIx64 "\n", describe(tile.key).c_str(), params_hash(params));
    std::printf("  size            %.0f m (%d samples per edge, %.3g m apart)\n", tile.size_m,
                static_cast<int>(params.tile.samples), tile.size_m / static_cast<double>(params.tile.samples - 1));
    std::printf("  vertices        %u (%u on the border)\n", s.vertices, s.border_vertices);
    std::printf("  triangles       %u terrain, %u water\n", s.triangles, s.water_triangles);
    std::printf("  heights         %.2f .. %.2f m\n", s.height_min_m, s.height_max_m);
    std::printf("  objects         %u farmland fields; %u hedgerow trees, %u trees, %u sheep, %u clouds\n", s.fields,
                s.hedgerow_trees, s.trees, s.sheep, s.clouds);
    std::printf("  max error       %.4f m  (%.5f of the tile's height range)\n", s.max_error_m, max_frac);
    if (params.sampling.mode == SamplingMode::Adaptive)
        std::printf("  error bound     %.4f m  (sampling.max_error %g of the world's height range)%s\n",
                    s.max_error_bound_m, params.sampling.max_error,
                    s.budget_reached ? "  NOT MET: stopped by sampling.max_triangles" : "");
    std::printf("  rms error       %.4f m  (%.5f)\n", s.rms_error_m, rms_frac);
    std::printf("  stages\n");
    for (int k = 0; k < kStageCount; ++k)
        std::printf("    %-10s %8.3f ms %5.1f%%\n", stage_name(static_cast<Stage>(k)), s.stage_ms[k],
                    total > 0.0 ? 100.0 * s.stage_ms[k] / total : 0.0);
    std::printf("    %-10s %8.3f ms\n", "total", total);
    std::printf("  hash            %016" PRIx64 "\n", hash);
    return 0;
}

} // namespace patchwork::cli
