#include "patchwork/bake.hpp"

#include "patchwork/build_tile.hpp"
#include "patchwork/error.hpp"
#include "patchwork/tile_codec.hpp"

#include <tbb/concurrent_queue.h>
#include <tbb/parallel_for.h>
#include <tbb/task_arena.h>

#include <atomic>
#include <chrono>
#include <mutex>
#include <set>
#include <thread>

namespace patchwork {

std::vector<TileKey> level_keys(const TileRegion& region, int level) {
    const TileRegion r = level_region(region, level);
    std::vector<TileKey> out;
    for (TileCoord c : r.coords()) out.push_back({level, c.x, c.z});
    return out;
}

BakeResult bake(const std::string& path, const WorldParams& params, const BakeOptions& opt) {
    using Clock = std::chrono::steady_clock;
    const auto start = Clock::now();
    BakeResult r;
    if (opt.level_min < 0 || opt.level_max > kMaxLevel || opt.level_min > opt.level_max)
        throw Error("bake: levels " + std::to_string(opt.level_min) + ":" + std::to_string(opt.level_max) + " must satisfy 0 <= A <= B <= " +
                    std::to_string(kMaxLevel));
    // The tiles to make are listed up front: a region that would not fit in memory is refused
    // here with its size, not discovered as an allocation failure (or an endless loop).
    constexpr uint64_t kMaxBakeTiles = uint64_t{1} << 24;
    uint64_t total = 0;
    for (int level = opt.level_min; level <= opt.level_max; ++level) total += level_region(opt.region, level).tile_count();
    if (total > kMaxBakeTiles)
        throw Error("bake: the region holds " + std::to_string(total) + " tiles over levels " + std::to_string(opt.level_min) + ":" +
                    std::to_string(opt.level_max) + "; one bake makes at most " + std::to_string(kMaxBakeTiles) +
                    " (bake it in smaller regions into the same cache)");
    if (const std::optional<std::string> why = TileCache::why_not_writable(path))
        throw Error("cannot write to cache '" + path + "': " + *why + "; nothing was baked");
    TileCache cache(path, params, TileCache::Mode::ReadWrite, opt.force_new);
    // Recorded first, so that a bake killed before its first commit still says what is missing.
    cache.add_request({opt.region, opt.level_min, opt.level_max, opt.shard_k, opt.shard_n});
    std::set<TileKey> stored;
    for (const TileKey& k : cache.keys()) stored.insert(k);
    std::vector<TileKey> pending;
    for (int level = opt.level_min; level <= opt.level_max; ++level)
        for (TileKey c : level_keys(opt.region, level)) {
            if (!in_shard(c, opt.shard_k, opt.shard_n)) continue;
            ++r.in_region;
            if (stored.count(c)) ++r.already;
            else pending.push_back(c);
        }

    // The writer: batches of encoded tiles (with their content rows), one transaction each.
    struct Row {
        TileKey key;
        std::vector<uint8_t> data;
        std::vector<StoredContent> contents;
    };
    tbb::concurrent_bounded_queue<std::optional<Row>> queue;
    queue.set_capacity(512);  // back-pressure: workers wait rather than fill memory
    std::atomic<bool> failed{false};
    std::mutex error_lock;  // the first failure's message, from the writer or a worker
    std::string error;
    std::atomic<uint64_t> committed{0};
    std::thread writer([&] {
        std::vector<std::pair<TileKey, std::vector<uint8_t>>> batch;
        std::vector<StoredContent> contents;
        auto last = Clock::now();
        const auto flush = [&] {
            if (batch.empty() || failed) return;
            try {
                cache.begin();
                try {
                    cache.put(batch);
                    cache.put_contents(contents);
                    cache.commit();
                } catch (...) {
                    cache.rollback();
                    throw;
                }
                committed += batch.size();
                if (opt.progress) opt.progress({committed, pending.size(), std::chrono::duration<double>(Clock::now() - start).count()});
                // Copied into the file while the workers go on (mostly waiting on the disk, off
                // the cores): left to SQLite, the copy of each 4 MB of log fell on a commit, and
                // the last of it on closing, after the last tile: 20-30 ms of a 16x16 bake's
                // 0.4 s (bench BM_BakeAllThreads).
                cache.checkpoint();
            } catch (const Error& e) {
                std::lock_guard<std::mutex> guard(error_lock);
                if (!failed.exchange(true)) error = e.what();
            }
            batch.clear();
            contents.clear();
            last = Clock::now();
        };
        std::optional<Row> row;
        for (;;) {
            queue.pop(row);
            if (!row) break;
            batch.emplace_back(row->key, std::move(row->data));
            for (StoredContent& c : row->contents) contents.push_back(std::move(c));
            if (batch.size() >= opt.batch_tiles || Clock::now() - last > std::chrono::milliseconds(500)) flush();
        }
        flush();
    });

    const Terrain terrain(params);
    tbb::task_arena arena(opt.threads > 0 ? opt.threads : tbb::task_arena::automatic);
    arena.execute([&] {
        tbb::parallel_for(tbb::blocked_range<size_t>(0, pending.size(), 1), [&](const tbb::blocked_range<size_t>& range) {
            for (size_t k = range.begin(); k != range.end() && !failed && !(opt.stop && opt.stop->load()); ++k) {
                // A tile that cannot be built stops the bake with its message; the exception
                // must not leave the worker while the writer thread runs (that terminates).
                try {
                    BuildContext ctx;
                    const Tile tile = build_tile(terrain, pending[k], ctx);
                    queue.push(Row{pending[k], encode_tile(tile), opt.contents ? opt.contents(tile) : std::vector<StoredContent>{}});
                } catch (const std::exception& e) {
                    std::lock_guard<std::mutex> guard(error_lock);
                    const std::string what = e.what();
                    if (!failed.exchange(true)) error = what.rfind("tile L", 0) == 0 ? what : describe(pending[k]) + ": " + what;
                }
            }
        });
    });
    queue.push(std::nullopt);
    writer.join();
    if (failed) throw Error(error);
    r.generated = committed;
    r.stopped = r.already + r.generated < r.in_region;
    r.seconds = std::chrono::duration<double>(Clock::now() - start).count();
    return r;
}


} // namespace patchwork
