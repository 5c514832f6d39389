// patchwork bake: generate a region into a tile cache, resumably.
#include "cli/option_values.hpp"
#include "app/commands.hpp"
#include "cli/progress_bar.hpp"
#include "cli/stop_signals.hpp"

#include "patchwork/bake.hpp"
#include "patchwork/tile_glb.hpp"
#include "tiles3d/gzip.hpp"
#include "tiles3d/implicit_tileset.hpp"

#include <cinttypes>
#include <cstdio>
#include <unistd.h>

namespace patchwork::cli {

int run_bake(const std::vector<std::string>& argv) {
    CommandLine cl("patchwork", "bake",
                   "Generates the tiles of the region not yet in the cache (an SQLite file, created if missing), so a\n"
                   "rerun resumes a killed bake. The region, levels and shard are recorded in the cache, so 'cache\n"
                   "info', 'verify' and 'merge' can say what is missing. A cache made for other world parameters or\n"
                   "another generator version is refused unless --force-new starts it afresh. Shows a progress bar\n"
                   "on a terminal, periodic lines otherwise. SIGINT or SIGTERM stops it: the tiles built are\n"
                   "committed and it exits 130 or 143.\n");
    BakeOptions opt;
    std::string path;
    LevelRange levels;
    Shard shard;
    bool quiet = false;
    cl.value("region", opt.region, [](const std::string& t) { return parse_region_option("region", t); }, "X0:X1,Z0:Z1",
             "the level-0 tiles X0..X1 x Z0..Z1, inclusive")
        .required();
    cl.text("cache", path, "FILE", "the tile cache to fill").required();
    cl.value("levels", levels, parse_levels, "A:B", "every level-A..B tile overlapping the region", "0:0");
    cl.integer("threads", opt.threads, 1, 1024, "N", "worker threads").default_text("$SLURM_CPUS_PER_TASK under Slurm, else one per core");
    cl.value("shard", shard, parse_shard, "K/N",
             "bake only the K-th of N deterministic slices of the region (merge the N files with 'cache merge')");
    cl.flag("force-new", opt.force_new, "start a cache made for other world parameters or generator version afresh");
    cl.flag("quiet", quiet, "no progress display");
    bool content = false;
    cl.flag("content", content,
            "also store each tile as serve sends it (meshopt GLB, and gzipped), so that serving from the cache reads bytes "
            "instead of writing a GLB");
    cl.add_world_options();
    if (!cl.parse(argv)) return 0;
    opt.level_min = levels.min, opt.level_max = levels.max;
    opt.shard_k = shard.k, opt.shard_n = shard.n;
    if (!cl.given("threads")) opt.threads = slurm_task_threads();
    const WorldParams params = cl.world();
    const Terrain terrain(params);
    const ImplicitTileset tileset(terrain, ImplicitTileset::kDefaultRootLevel);  // content options depend on the world and the level only
    if (content)
        opt.contents = [&tileset](const Tile& t) {
            const TileCompression c = TileCompression::Meshopt;
            std::vector<uint8_t> glb = tile_glb(t, tileset.content_options(t.key.level, c));
            std::vector<uint8_t> gz = gzip_compressed(glb);
            return std::vector<StoredContent>{{t.key, encoding_name(c), std::move(glb)}, {t.key, encoding_name(c) + ".gz", std::move(gz)}};
        };

    ProgressBar::Options shown;
    shown.unit = "tiles";
    shown.lines_off_terminal = true;  // a bake under Slurm logs a line every 5 s
    shown.quiet = quiet;
    BakeResult r;
    StopSignals signals;
    opt.stop = &signals.requested();
    {
        ProgressBar bar("bake", shown);
        opt.progress = [&](const BakeProgress& p) { bar.update(p.done, p.total); };
        r = bake(path, params, opt);
    }
    if (r.stopped) {
        std::printf("stopped by %s: baked %" PRIu64 " tiles into %s, %" PRIu64 " of the %" PRIu64
                    " tiles are there; the same bake again makes the rest\n",
                    signals.name(), r.generated, path.c_str(), r.already + r.generated, r.in_region);
        return signals.exit_status();
    }
    std::printf("baked %" PRIu64 " tiles into %s in %.2f s (%.1f tiles/s); %" PRIu64 " of the %" PRIu64
                " tiles in this %s were already there\n",
                r.generated, path.c_str(), r.seconds, r.seconds > 0 ? static_cast<double>(r.generated) / r.seconds : 0.0, r.already,
                r.in_region, opt.shard_n > 1 ? "shard" : "region");
    return 0;
}

} // namespace patchwork::cli
