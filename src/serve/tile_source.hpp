// TileSource: where `patchwork serve` gets a tile's GLB. In order: a memory cache of recent
// answers (bounded in bytes, least recently used out first), the tile cache file (when one is
// given), and the generation queue: a bounded FIFO served by worker threads, each with its own
// scratch buffers. Concurrent requests for one tile share one build. Tiles built here are written
// back to the cache file by one writer thread in batches (one transaction each), the cache's
// single writer, so a killed server loses at most the last batch and never leaves a torn row.
#pragma once

#include "patchwork/terrain.hpp"
#include "patchwork/tile_glb.hpp"
#include "patchwork/tile.hpp"
#include "patchwork/tile_coord.hpp"

#include <atomic>
#include <condition_variable>
#include <cstdint>
#include <deque>
#include <functional>
#include <future>
#include <list>
#include <map>
#include <memory>
#include <mutex>
#include <optional>
#include <string>
#include <thread>
#include <vector>

namespace patchwork {
class TileCache;
}

namespace patchwork::serve {

/// A tile's answer: the GLB bytes and their ETag (the tile's content hash, quoted).
struct TileContent {
    std::vector<uint8_t> glb;
    std::string etag;
};
using ContentPtr = std::shared_ptr<const TileContent>;

struct TileSourceOptions {
    int threads = 1;                  ///< generation workers, >= 1
    size_t queue_capacity = 128;      ///< tiles waiting to be built, at most; then get() says busy
    size_t memory_bytes = 256u << 20; ///< the memory cache's budget (0: none)
    std::string cache_path;           ///< the tile cache file; empty for none
    /// How a tile of a level becomes GLB (ImplicitTileset::content_options); default options
    /// when empty.
    std::function<TileGlbOptions(int level)> content_options;
};

struct TileSourceStats {
    uint64_t from_memory = 0, from_cache = 0, generated = 0, busy = 0, failed = 0, corrupt_rows = 0;
    uint64_t written_back = 0;
};

class TileSource {
public:
    /// Opens the cache (ReadWrite, created if missing: a cache for another world or generator
    /// version is refused with patchwork::Error) and starts the workers.
    TileSource(const Terrain& terrain, const TileSourceOptions& options);
    /// stop(), then joins everything.
    ~TileSource();
    TileSource(const TileSource&) = delete;
    TileSource& operator=(const TileSource&) = delete;

    /// The tile's content, waiting for its build if need be; nullopt when the generation queue is
    /// full (the caller answers 503). Throws patchwork::Error when the build failed.
    std::optional<ContentPtr> get(TileKey key);

    /// Stops taking work: tiles still waiting are refused (their callers get Error), builds in
    /// progress finish, and everything built is written back before the cache is closed.
    void stop();

    TileSourceStats stats() const;

private:
    struct Job {
        std::promise<ContentPtr> promise;
        std::shared_future<ContentPtr> future = promise.get_future().share();
    };

    ContentPtr content_of(const Tile& tile) const;
    ContentPtr from_memory(TileKey key);
    void remember(TileKey key, const ContentPtr& content);
    void work();
    void write_back();

    const Terrain& terrain_;
    TileSourceOptions options_;
    std::unique_ptr<TileCache> cache_;
    mutable std::mutex cache_mutex_;  // one connection: every use of cache_ holds it

    mutable std::mutex memory_mutex_;
    std::list<std::pair<TileKey, ContentPtr>> lru_;  // most recent first
    std::map<TileKey, std::list<std::pair<TileKey, ContentPtr>>::iterator> lru_index_;
    size_t memory_used_ = 0;

    mutable std::mutex queue_mutex_;
    std::condition_variable queue_ready_;
    std::deque<TileKey> waiting_;
    std::map<TileKey, std::shared_ptr<Job>> jobs_;  // waiting or being built
    bool stopping_ = false;
    std::vector<std::thread> workers_;

    std::mutex writes_mutex_;
    std::condition_variable writes_ready_;
    std::vector<std::pair<TileKey, std::vector<uint8_t>>> writes_;
    bool writer_stopping_ = false;
    std::thread writer_;

    std::atomic<uint64_t> from_memory_{0}, from_cache_{0}, generated_{0}, busy_{0}, failed_{0}, corrupt_{0}, written_{0};
};

} // namespace patchwork::serve
