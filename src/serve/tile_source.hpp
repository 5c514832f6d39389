// TileSource: where `patchwork serve` gets a tile's GLB in one compression, without making a
// connection wait on a thread. In order: a memory cache of recent answers (bounded in bytes,
// least recently used out first), the tile cache file (when one is given; read by reader
// threads, never by the event loop) — its content row of that encoding if it has one, else its
// tile row, decoded and written as GLB — and the generation queue: a bounded FIFO served by
// worker threads. Concurrent requests for one tile share one build. What is built or encoded
// here is written back to the cache file (tile rows and content rows) by one background thread
// in batches (one transaction each), the cache's single writer, so a killed server loses at most
// the last batch and never leaves a torn row.
//
// gzip. A tile's GLB gzips to about two thirds (meshoptimizer's codec leaves its bytes for a
// general compressor to finish), but zlib takes longer than the tile took to build. So a tile is
// first answered as it is, and the background thread gzips it while no build or read is waiting,
// puts that beside it in memory and in the cache ("meshopt4.gz" content rows), and serves it
// from then on to clients that accept gzip.
//
// Fairness: a client (an address) may have at most builds_per_client builds queued or running
// on its behalf; past it its request is answered TooMany (429), so one client cannot fill the
// queue the others share. With cache_only no tile is built: a tile the cache does not hold is
// Missing (404).
#pragma once

#include "patchwork/terrain.hpp"
#include "patchwork/tile.hpp"
#include "patchwork/tile_cache.hpp"
#include "patchwork/tile_coord.hpp"
#include "patchwork/tile_glb.hpp"

#include <array>
#include <atomic>
#include <chrono>
#include <condition_variable>
#include <cstdint>
#include <deque>
#include <functional>
#include <list>
#include <map>
#include <memory>
#include <mutex>
#include <optional>
#include <string>
#include <thread>
#include <vector>

namespace patchwork::serve {

/// Which bytes: a tile in one compression.
struct ContentKey {
    TileKey tile;
    TileCompression compression = TileCompression::Meshopt;
    friend auto operator<=>(const ContentKey&, const ContentKey&) = default;
};

/// A tile's answer: the GLB bytes and their ETag, and once made, the same gzipped (for a client
/// that accepts gzip) with its own ETag; empty until then.
struct TileContent {
    std::vector<uint8_t> glb;
    std::string etag;
    std::vector<uint8_t> gzip;
    std::string gzip_etag;
};
using ContentPtr = std::shared_ptr<const TileContent>;

struct TileSourceOptions {
    int threads = 1;                  ///< generation workers, >= 1
    int readers = 2;                  ///< cache readers (with a cache), >= 1
    size_t queue_capacity = 128;      ///< tiles waiting to be built (or read), at most; then Busy
    size_t builds_per_client = 16;    ///< builds queued or running for one client, at most; then TooMany
    size_t memory_bytes = 256u << 20; ///< the memory cache's budget (0: none)
    std::string cache_path;           ///< the tile cache file; empty for none
    bool cache_only = false;          ///< never build: what the cache lacks is Missing (needs cache_path)
    /// How a tile of a level becomes GLB in a compression (ImplicitTileset::content_options);
    /// default options of that compression when empty.
    std::function<TileGlbOptions(int level, TileCompression c)> content_options;
};

/// How a get() ended.
enum class TileOutcome {
    Ready,    ///< `content` holds the answer
    Busy,     ///< the queue is full: retry shortly (503)
    TooMany,  ///< this client has builds_per_client builds in progress: retry shortly (429)
    Missing,  ///< cache_only and the cache does not hold it (404)
    Failed,   ///< the build threw, or the server is stopping: `error` says why (500)
};

struct TileResult {
    TileOutcome outcome = TileOutcome::Failed;
    ContentPtr content;
    std::string error;
};
using TileDone = std::function<void(TileResult)>;

/// Upper bounds of the build-time histogram's buckets, seconds (the last bucket is +Inf).
inline constexpr std::array<double, 11> kBuildSecondsBuckets = {0.001, 0.002, 0.005, 0.01, 0.02, 0.05, 0.1, 0.2, 0.5, 1.0, 2.0};

struct TileSourceStats {
    uint64_t from_memory = 0;
    uint64_t from_cache = 0;        ///< a content row read as it is
    uint64_t from_cache_tile = 0;   ///< a tile row decoded and written as GLB
    uint64_t generated = 0, busy = 0, too_many = 0, missing = 0, failed = 0, corrupt_rows = 0;
    uint64_t written_back = 0;      ///< tile rows and content rows
    uint64_t not_written_back = 0;  ///< rows the cache refused (a full disk), served anyway
    size_t queued = 0;  ///< tiles waiting to be read or built now
    std::array<uint64_t, kBuildSecondsBuckets.size() + 1> build_buckets{};  ///< builds per bucket (not cumulative)
    double build_seconds = 0.0;                                              ///< the builds' total
};

class TileSource {
public:
    /// Opens the cache (ReadWrite, created if missing; a cache for another world or generator
    /// version is refused with patchwork::Error) and starts the threads.
    TileSource(const Terrain& terrain, const TileSourceOptions& options);
    /// stop(), then joins everything.
    ~TileSource();
    TileSource(const TileSource&) = delete;
    TileSource& operator=(const TileSource&) = delete;

    /// The tile's content for `client`: `done` is called exactly once, on this thread when the
    /// answer is at hand (memory, Busy, TooMany) or later on a reader or worker thread.
    void get(ContentKey key, const std::string& client, TileDone done);

    /// Stops taking work: tiles still waiting are answered Failed, builds in progress finish, and
    /// everything built is written back before the cache is closed.
    void stop();

    TileSourceStats stats() const;

private:
    struct Job {
        std::string client;          // whose builds_per_client it counts against
        std::vector<TileDone> waiters;
    };
    struct Read {
        ContentKey key;
        std::string client;
        TileDone done;
    };

    ContentPtr content_of(const Tile& tile, TileCompression c) const;
    ContentPtr from_memory(const ContentKey& key);
    void remember(const ContentKey& key, const ContentPtr& content, bool replace = false);
    void build_later(const ContentKey& key, const std::string& client, TileDone done);
    void read();
    std::optional<TileResult> read_cache(const ContentKey& key);
    void work();
    void build(const ContentKey& key);
    void write_later(std::optional<std::pair<TileKey, std::vector<uint8_t>>> tile_row, std::optional<StoredContent> content_row);
    void gzip_later(const ContentKey& key, const ContentPtr& content);
    void background();
    void write_batch();
    void gzip_while_idle();
    bool idle() const;

    const Terrain& terrain_;
    TileSourceOptions options_;
    std::unique_ptr<TileCache> cache_;
    bool write_back_ = false;         // built tiles go into cache_ (it is writable and not cache_only)
    // The write-back's failures (background thread only): rows lost since it last worked, and
    // whether and when that was said.
    uint64_t unwritten_ = 0;
    bool write_failure_reported_ = false;
    std::optional<std::chrono::steady_clock::time_point> last_failure_report_;
    mutable std::mutex cache_mutex_;  // one connection: every use of cache_ holds it

    mutable std::mutex memory_mutex_;
    std::list<std::pair<ContentKey, ContentPtr>> lru_;  // most recent first
    std::map<ContentKey, std::list<std::pair<ContentKey, ContentPtr>>::iterator> lru_index_;
    size_t memory_used_ = 0;

    mutable std::mutex queue_mutex_;
    std::condition_variable queue_ready_, reads_ready_;
    std::deque<ContentKey> waiting_;                   // to build, in order
    std::map<ContentKey, std::shared_ptr<Job>> jobs_;  // waiting or being built
    std::map<std::string, size_t> client_builds_;   // jobs counted against each client
    std::deque<Read> reads_;                        // to read from the cache, in order
    bool stopping_ = false;
    std::vector<std::thread> workers_, readers_;

    std::mutex writes_mutex_;
    std::condition_variable writes_ready_;
    std::vector<std::pair<TileKey, std::vector<uint8_t>>> writes_;  // tile rows
    std::vector<StoredContent> content_writes_;
    std::deque<std::pair<ContentKey, ContentPtr>> to_gzip_;         // answered as they are, not yet gzipped
    size_t to_gzip_bytes_ = 0;
    bool writer_stopping_ = false;
    std::thread background_;

    mutable std::mutex histogram_mutex_;
    std::array<uint64_t, kBuildSecondsBuckets.size() + 1> build_buckets_{};
    double build_seconds_ = 0.0;

    std::atomic<uint64_t> from_memory_{0}, from_cache_{0}, from_cache_tile_{0}, generated_{0}, busy_{0}, too_many_{0}, missing_{0}, failed_{0},
        corrupt_{0}, written_{0}, not_written_{0};
};

} // namespace patchwork::serve
