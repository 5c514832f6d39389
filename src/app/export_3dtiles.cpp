// export --format 3dtiles: the layout `patchwork serve` answers (implicit_tileset.hpp), as
// files, so any static web server or bucket can host a baked world. Only the tiles of the
// chosen levels overlapping the region have content; the subtree files say so, and hold their
// ancestors as empty tiles for traversal.
//
// Any size in bounded memory: tiles stream through a pipeline (a few per worker in flight),
// each file is written under a temporary name and renamed, and listed in the shard's manifest
// once it is in place (export_manifest.hpp). A rerun, or a run of another shard, reads every
// manifest and writes only what none lists, so a killed export resumes and N shards into one
// directory make the files of one run. tileset.json and the web viewer come last: a run's
// tileset appears when that run's tiles are all there.
#include "app/export_3dtiles.hpp"

#include "app/export_manifest.hpp"
#include "cli/progress_bar.hpp"
#include "cli/stop_signals.hpp"

#include "tiles3d/gzip.hpp"
#include "patchwork/atomic_file.hpp"
#include "patchwork/build_tile.hpp"
#include "patchwork/cached_tile.hpp"
#include "patchwork/error.hpp"
#include "patchwork/hash.hpp"
#include "patchwork/tile_cache.hpp"
#include "patchwork/tile_glb.hpp"

#include <tbb/parallel_pipeline.h>
#include <tbb/task_arena.h>

#include <chrono>
#include <cinttypes>
#include <cstdio>
#include <mutex>

namespace patchwork::cli {

namespace {

namespace fs = std::filesystem;
using Clock = std::chrono::steady_clock;

// Each shard writes under its own temporary names; a rerun of the shard writes over what a
// killed run left.
std::string temp_suffix(Shard s) { return ".tmp-" + std::to_string(s.k) + "-of-" + std::to_string(s.n); }

void publish(const fs::path& dir, const std::string& path, std::span<const uint8_t> bytes, const std::string& suffix) {
    const fs::path file = dir / path;
    std::error_code ec;
    fs::create_directories(file.parent_path(), ec);
    if (ec) throw Error("cannot create '" + file.parent_path().string() + "': " + ec.message());
    write_file_atomically(file, bytes, suffix);
}

std::string join(const std::vector<std::string>& parts, const char* sep) {
    std::string s;
    for (const std::string& p : parts) s += (s.empty() ? "" : sep) + p;
    return s;
}

// A new or empty directory gets the record; one holding this same export is continued; any
// other is refused, naming what differs.
void open_directory(const fs::path& dir, const ExportRecord& record, const std::string& suffix) {
    std::error_code ec;
    const fs::file_status status = fs::symlink_status(dir, ec);
    if (fs::exists(status) && !fs::is_directory(fs::status(dir, ec)))
        throw Error("--out '" + dir.string() + "' exists and is not a directory");
    const fs::path record_path = dir / "manifests" / "export.json";
    const auto refuse_other = [&](const ExportRecord& there) {
        const std::vector<std::string> d = record.differences(there);
        if (!d.empty())
            throw Error("--out '" + dir.string() + "' holds another export (" + join(d, "; ") +
                        "): export into another directory, or remove this one");
    };
    if (fs::exists(record_path, ec)) {
        refuse_other(ExportRecord::read(record_path));
        return;
    }
    // Empty, or holding only manifests/ (another shard started at the same moment).
    if (fs::exists(status))
        for (auto it = fs::directory_iterator(dir, ec); !ec && it != fs::directory_iterator(); it.increment(ec))
            if (it->path().filename() != "manifests")
                throw Error("--out '" + dir.string() + "' holds files but no export record (manifests/export.json): an export "
                            "writes a new or empty directory, or continues one it wrote");
    const std::string json = record.json();
    publish(dir, "manifests/export.json", std::span(reinterpret_cast<const uint8_t*>(json.data()), json.size()), suffix);
    // Another run that raced this one with other arguments renamed its record last: one of the
    // two stops here.
    refuse_other(ExportRecord::read(record_path));
}

// One tile through the pipeline.
struct TileJob {
    TileKey key;
    std::string path;
    uint64_t hash = 0, size = 0;
    TileGlbSummary summary;
    bool from_cache = false;
};

} // namespace

int export_3dtiles(const TilesetExport& e, const WorldParams& params) {
    const auto start = Clock::now();
    const ExportPlan plan(params, e.scope);
    const ImplicitTileset& tileset = plan.tileset();
    const TileCompression compression = e.scope.delivery.compression;
    const std::string encoding = encoding_name(compression);
    const Shard shard = e.shard;
    const std::string suffix = temp_suffix(shard);
    const fs::path dir = fs::absolute(e.dir);

    // The cache is opened first: one for another world is refused before the directory is touched.
    std::optional<TileCache> cache;
    if (!e.from_cache.empty()) cache.emplace(e.from_cache, params, TileCache::Mode::ReadOnly);
    open_directory(e.dir, plan.record(), suffix);  // (messages name the directory as given)
    const ManifestIndex listed = ManifestIndex::read(dir);
    // Done: listed, and there with the listed size (a file deleted or cut short since is
    // written again; other damage is for --verify to find).
    const auto done = [&](const std::string& path) {
        const ManifestIndex::Entry* entry = listed.find(path);
        std::error_code ec;
        return entry && fs::file_size(dir / path, ec) == entry->size && !ec;
    };
    ShardManifest manifest(dir, shard);
    // SIGINT and SIGTERM stop the pipeline: the tiles in flight are written and listed.
    const StopSignals signals;

    uint64_t owned = 0, already = 0;
    {
        ExportPlan::TileCursor cursor(plan);
        for (TileKey k; cursor.next(k);)
            if (ExportPlan::owns_tile(k, shard)) ++owned, already += done(plan.tile_path(k));
    }

    size_t subtrees_owned = 0, subtrees_written = 0;
    const auto write_listed = [&](const std::string& path, std::span<const uint8_t> bytes) {
        publish(dir, path, bytes, suffix);
        manifest.add(path, hash_bytes(bytes.data(), bytes.size()), bytes.size());
    };
    const std::vector<ImplicitTile>& roots = plan.subtree_roots();
    for (size_t i = 0; i < roots.size(); ++i) {
        if (!ExportPlan::owns_subtree(i, shard)) continue;
        ++subtrees_owned;
        const std::string path = tileset.subtree_path(roots[i]);
        const bool need = !done(path), need_gz = e.scope.gzip && !done(path + ".gz");
        if (!need && !need_gz) continue;
        const std::vector<uint8_t> bytes = tileset.subtree_file(roots[i]);
        if (need) write_listed(path, bytes), ++subtrees_written;
        if (need_gz) write_listed(path + ".gz", gzip_compressed(bytes));
    }
    manifest.flush();

    ProgressBar::Options shown;
    shown.unit = "tiles";
    shown.lines_off_terminal = true;  // a task of a Slurm array logs a line every 5 s
    shown.quiet = e.quiet;
    uint64_t written = 0, from_cache = 0, bytes = 0, triangles = 0, instances = 0;
    std::vector<uint64_t> per_level(kMaxLevel + 1, 0);
    if (owned > already) {
        ProgressBar bar("export", shown);
        std::mutex cache_mutex;
        ExportPlan::TileCursor cursor(plan);
        // Serial: the next tile of this shard that no manifest lists.
        const auto next_tile = [&](tbb::flow_control& fc) {
            TileJob job;
            while (!signals.requested() && cursor.next(job.key)) {
                if (!ExportPlan::owns_tile(job.key, shard)) continue;
                job.path = plan.tile_path(job.key);
                if (!done(job.path)) return job;
            }
            fc.stop();
            return job;
        };
        // Parallel: the tile's bytes (a cache's content row as it is, its tile row, or built),
        // written into place.
        const auto make_tile = [&](TileJob job) {
            std::vector<uint8_t> glb;
            std::optional<std::vector<uint8_t>> row;
            if (cache) {
                std::lock_guard lock(cache_mutex);
                for (ContentRow& c : cache->get_contents(job.key))
                    if (c.encoding == encoding) glb = std::move(c.data);
                if (glb.empty()) row = cache->get(job.key);
            }
            job.from_cache = !glb.empty();
            if (glb.empty()) {
                Tile tile;
                try {
                    BuildContext ctx;
                    const auto report = [](const std::string& m) { std::fprintf(stderr, "export: %s\n", m.c_str()); };
                    tile = row ? load_or_build(row, plan.terrain(), job.key, report, &job.from_cache) : build_tile(plan.terrain(), job.key, ctx);
                } catch (const std::exception& x) {
                    throw Error(describe(job.key) + ": " + x.what());
                }
                glb = tile_glb(tile, tileset.content_options(job.key.level), &job.summary);
            }
            publish(dir, job.path, glb, suffix);
            job.hash = hash_bytes(glb.data(), glb.size()), job.size = glb.size();
            return job;
        };
        // Serial: listed in the manifest once it is in place.
        const auto list_tile = [&](const TileJob& job) {
            manifest.add(job.path, job.hash, job.size);
            ++written, bytes += job.size, from_cache += job.from_cache;
            triangles += job.summary.triangles, instances += job.summary.instances;
            ++per_level[static_cast<size_t>(job.key.level)];
            bar.update(already + written, owned);
        };
        tbb::task_arena arena(e.threads > 0 ? e.threads : tbb::task_arena::automatic);
        arena.execute([&] {
            // A few tiles per worker in flight: memory stays that of a handful of tiles,
            // whatever the export's size.
            tbb::parallel_pipeline(4 * static_cast<size_t>(arena.max_concurrency()),
                                   tbb::make_filter<void, TileJob>(tbb::filter_mode::serial_in_order, next_tile) &
                                       tbb::make_filter<TileJob, TileJob>(tbb::filter_mode::parallel, make_tile) &
                                       tbb::make_filter<TileJob, void>(tbb::filter_mode::serial_out_of_order, list_tile));
        });
    }
    manifest.flush();
    if (signals.requested()) {
        std::printf("stopped by %s: wrote %" PRIu64 " tiles; %" PRIu64 " of the %" PRIu64
                    " tiles of this %s are there; the same export again writes the rest\n",
                    signals.name(), written, already + written, owned, shard.n > 1 ? "shard" : "export");
        return signals.exit_status();
    }

    for (const ExportPlan::SharedFile& f : plan.shared_files()) publish(dir, f.path, f.bytes, suffix);
    manifest.complete();

    const double seconds = std::chrono::duration<double>(Clock::now() - start).count();
    const std::string of_shard = shard.n > 1 ? " (shard " + std::to_string(shard.k) + "/" + std::to_string(shard.n) + ")" : "";
    std::printf("exported %" PRIu64 " tiles%s (%" PRIu64 " triangles, %" PRIu64 " instances, %.1f MB of glTF%s) of world %016" PRIx64
                " as a 3D Tiles 1.1 tileset (root level %d) in %.2f s (%.1f tiles/s); %" PRIu64 " of the %" PRIu64
                " tiles of this %s were already there\n",
                written, of_shard.c_str(), triangles, instances, static_cast<double>(bytes) / 1e6,
                cache ? (", " + std::to_string(from_cache) + " from the cache").c_str() : "", params_hash(params), e.scope.root_level,
                seconds, seconds > 0 ? static_cast<double>(written) / seconds : 0.0, already, owned, shard.n > 1 ? "shard" : "export");
    for (int level = e.scope.levels.max; level >= e.scope.levels.min; --level)
        if (per_level[static_cast<size_t>(level)]) std::printf("  level %d: %" PRIu64 " tiles\n", level, per_level[static_cast<size_t>(level)]);
    const size_t viewer_files = plan.shared_files().size() - (e.scope.gzip ? 2 : 1);
    std::printf("wrote tileset.json, %zu of %zu subtrees, %" PRIu64 " tiles%s to %s\n", subtrees_written, subtrees_owned, written,
                viewer_files ? (" and the web viewer (" + std::to_string(viewer_files) + " files)").c_str() : "", dir.string().c_str());
    return 0;
}

} // namespace patchwork::cli
