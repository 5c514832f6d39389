#include "patchwork/bake.hpp"

#include "patchwork/build_tile.hpp"
#include "patchwork/error.hpp"
#include "patchwork/hash.hpp"
#include "patchwork/tile_codec.hpp"

#include <tbb/concurrent_queue.h>
#include <tbb/parallel_for.h>
#include <tbb/task_arena.h>

#include <atomic>
#include <chrono>
#include <set>
#include <thread>

namespace patchwork {

bool in_shard(TileCoord c, uint32_t k, uint32_t n) {
    if (n <= 1) return true;
    // Independent of the world seed, so a shard is the same slice for every world.
    return hash_coords(0x5348415244ull, HashPurpose::InteriorSample, c.x, c.z) % n == k;
}

BakeResult bake(const std::string& path, const WorldParams& params, const BakeOptions& opt) {
    using Clock = std::chrono::steady_clock;
    const auto start = Clock::now();
    TileCache cache(path, params, TileCache::Mode::ReadWrite, opt.force_new);

    BakeResult r;
    std::set<TileCoord> stored;
    for (const auto& [c, lod] : cache.keys())
        if (lod == 0) stored.insert(c);
    std::vector<TileCoord> pending;
    for (TileCoord c : opt.region.coords()) {
        if (!in_shard(c, opt.shard_k, opt.shard_n)) continue;
        ++r.in_region;
        if (stored.count(c)) ++r.already;
        else pending.push_back(c);
    }

    // The writer: batches of encoded tiles, one transaction each.
    using Row = std::pair<TileCoord, std::vector<uint8_t>>;
    tbb::concurrent_bounded_queue<std::optional<Row>> queue;
    queue.set_capacity(512);  // back-pressure: workers wait rather than fill memory
    std::atomic<bool> failed{false};
    std::string error;
    std::atomic<uint64_t> committed{0};
    std::thread writer([&] {
        std::vector<Row> batch;
        auto last = Clock::now();
        const auto flush = [&] {
            if (batch.empty() || failed) return;
            try {
                cache.put(batch);
                committed += batch.size();
                if (opt.progress) opt.progress({committed, pending.size(), std::chrono::duration<double>(Clock::now() - start).count()});
            } catch (const Error& e) {
                error = e.what();
                failed = true;
            }
            batch.clear();
            last = Clock::now();
        };
        std::optional<Row> row;
        for (;;) {
            queue.pop(row);
            if (!row) break;
            batch.push_back(std::move(*row));
            if (batch.size() >= opt.batch_tiles || Clock::now() - last > std::chrono::milliseconds(500)) flush();
        }
        flush();
    });

    const Terrain terrain(params);
    tbb::task_arena arena(opt.threads > 0 ? opt.threads : tbb::task_arena::automatic);
    arena.execute([&] {
        tbb::parallel_for(tbb::blocked_range<size_t>(0, pending.size(), 1), [&](const tbb::blocked_range<size_t>& range) {
            for (size_t k = range.begin(); k != range.end() && !failed; ++k) {
                BuildContext ctx;
                TileBuildOptions bo;
                bo.measure_error = false;
                queue.push(Row{pending[k], encode_tile(build_tile(terrain, pending[k], ctx, bo))});
            }
        });
    });
    queue.push(std::nullopt);
    writer.join();
    if (failed) throw Error(error);
    r.generated = committed;
    r.seconds = std::chrono::duration<double>(Clock::now() - start).count();
    return r;
}

Tile load_or_build(const std::optional<std::vector<uint8_t>>& row, const Terrain& terrain, TileCoord c,
                   const std::function<void(const std::string&)>& on_corrupt, bool* from_cache) {
    if (from_cache) *from_cache = false;
    if (row) {
        try {
            Tile t = decode_tile(*row);
            if (t.coord == c) {
                if (from_cache) *from_cache = true;
                return t;
            }
            throw Error("corrupt tile: the row holds tile (" + std::to_string(t.coord.x) + ", " + std::to_string(t.coord.z) + ")");
        } catch (const Error& e) {
            if (on_corrupt) on_corrupt("tile (" + std::to_string(c.x) + ", " + std::to_string(c.z) + "): " + e.what() + "; regenerating it");
        }
    }
    BuildContext ctx;
    TileBuildOptions bo;
    bo.measure_error = false;
    return build_tile(terrain, c, ctx, bo);
}

} // namespace patchwork
