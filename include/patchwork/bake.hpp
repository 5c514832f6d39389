// Baking: generating a region of tiles into a TileCache. Tiles are built on oneTBB workers and
// committed by one writer thread in batches (transactions), so a killed bake leaves only whole
// batches, and a rerun skips every tile already stored: it resumes where it stopped. The
// stored bytes do not depend on thread count or order, so any bake of a region, interrupted or
// sharded or not, stores the same rows.
#pragma once

#include "patchwork/bake_request.hpp"
#include "patchwork/region.hpp"
#include "patchwork/tile_cache.hpp"
#include "patchwork/world_params.hpp"

#include <atomic>
#include <cstdint>
#include <functional>
#include <optional>
#include <string>

namespace patchwork {

/// The level-`level` tiles that overlap a region given in level-0 tiles, row by row.
std::vector<TileKey> level_keys(const TileRegion& region, int level);

struct BakeProgress {
    uint64_t done = 0;      ///< tiles committed in this run
    uint64_t total = 0;     ///< tiles this run has to make
    double seconds = 0.0;   ///< since the run started
};

struct BakeOptions {
    TileRegion region;              ///< in level-0 tiles; each level bakes the tiles overlapping it
    int level_min = 0, level_max = 0;  ///< the levels to bake, 0 <= level_min <= level_max <= kMaxLevel
    int threads = 0;                ///< 0: one per core
    uint32_t shard_k = 0, shard_n = 1;
    bool force_new = false;         ///< start a fresh cache even if it was made for another world
    size_t batch_tiles = 64;        ///< tiles per transaction (or 0.5 s, whichever first)
    std::function<void(const BakeProgress&)> progress;  ///< called from the writer thread after each commit
    /// Content rows to store beside each tile (what a server sends for it), made on the worker
    /// that built it and committed with it; none when empty.
    std::function<std::vector<StoredContent>(const Tile&)> contents;
    /// When set (by a signal handler, say), no new tile is started; what was built is still
    /// committed, and bake returns with BakeResult::stopped. Null: run to the end.
    const std::atomic<bool>* stop = nullptr;
};

struct BakeResult {
    uint64_t in_region = 0;    ///< tiles of the region in this shard
    uint64_t already = 0;      ///< of those, already in the cache
    uint64_t generated = 0;    ///< built and committed by this run
    double seconds = 0.0;
    bool stopped = false;      ///< options.stop came before every tile was made
};

/// Bakes into the cache at `path`; throws patchwork::Error (cache refused, disk full, …) after
/// stopping the workers; whatever was committed before stays.
BakeResult bake(const std::string& path, const WorldParams& params, const BakeOptions& options);

} // namespace patchwork
