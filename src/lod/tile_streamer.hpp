// TileStreamer: which tiles the viewer needs, built on worker threads (DESIGN.md §6, §8).
// Plain C++: no GL, tested without a window. Tiles are named by TileKey, any level.
//
// Two ways to say what is wanted; a streamer normally uses one of them:
//
// update(wanted, keep) — an explicit list, normally select_lod's cut in priority order:
//  * the wanted set is `wanted` as given (duplicates after the first ignored);
//  * every tile neither wanted nor in `keep` is dropped at once: a request not started yet is
//    cancelled, a finished tile moves to an LRU of recently dropped tiles. `keep` is what is
//    being drawn (drawn_tiles): a parent standing in for children still being built stays
//    resident until drawn_tiles stops drawing it. Keep starts no requests. There is no
//    distance hysteresis here: select_lod has its own, and the LRU catches quick returns.
//
// update(camera, forward) — level 0 only, by radius (the first viewer's rule; kept for callers
// that stream a ring of level-0 tiles, and tested):
//  * the wanted set is every level-0 tile whose centre lies within load_radius_m of the camera
//    (in x, z), ordered nearest first with tiles in front of the camera ahead of those behind;
//  * tiles whose centre is beyond load_radius_m + drop_margin_m are dropped (the margin is
//    hysteresis: a camera wobbling on the edge does not reload a tile every frame).
//
// Either way, new requests start in priority order while fewer than max_in_flight are
// running; a tile still in the LRU comes back from there without being rebuilt.
// Finished tiles come back through a concurrent queue; the main thread takes them with
// pop_finished (and decides how many to upload per frame). Memory is bounded: wanted and kept
// tiles, max_in_flight requests, the LRU's capacity.
//
// The payload is whatever `build` makes from a key (the viewer packs a Tile for the GPU); it must
// be safe to call from several threads at once. All other members are for one thread.
//
// TileStreamerCore holds all of it with type-erased payloads (tile_streamer.cpp); TileStreamer<T>
// is the typed face over it, a few lines of casts.
#pragma once

#include "patchwork/tile_coord.hpp"

#include <glm/vec3.hpp>

#include <cstddef>
#include <cstdint>
#include <functional>
#include <memory>
#include <span>
#include <string>
#include <vector>

namespace patchwork {

struct StreamerOptions {
    double tile_size_m = 256.0;   ///< the world's tile size (> 0)
    double load_radius_m = 1200;  ///< update(camera, forward): tiles whose centre is nearer are wanted (> 0)
    double drop_margin_m = 300;   ///< update(camera, forward): tiles are dropped beyond load_radius_m + this (>= 0)
    size_t max_in_flight = 8;     ///< requests running at once (>= 1)
    size_t lru_tiles = 64;        ///< recently dropped tiles kept for a quick return
    int threads = 0;              ///< worker threads (0: one per core, leaving the main thread free to render)
};

struct StreamerStats {
    size_t wanted = 0;          ///< tiles in the wanted set
    size_t resident = 0;        ///< tiles handed to the caller and not dropped (wanted or kept)
    size_t in_flight = 0;       ///< requests running or queued on workers
    size_t ready = 0;           ///< finished, waiting for pop_finished
    size_t cached = 0;          ///< in the LRU
    uint64_t generated = 0;     ///< tiles built since the start
    uint64_t dropped = 0;       ///< tiles dropped since the start
    uint64_t cancelled = 0;     ///< requests cancelled before they started
    uint64_t failed = 0;        ///< builds that threw (asked for again by a later update)
    uint64_t from_cache = 0;    ///< tiles that came back from the LRU
    double tiles_per_s = 0.0;   ///< built per second over the last two seconds
};

/// The streamer with payloads of any type (std::shared_ptr<const void>): every rule of the
/// header comment. Destroying it cancels what has not started and waits for what has.
class TileStreamerCore {
public:
    using Payload = std::shared_ptr<const void>;
    using Builder = std::function<Payload(TileKey)>;
    struct Finished {
        TileKey key;
        Payload payload;
    };

    TileStreamerCore(StreamerOptions options, Builder build);
    ~TileStreamerCore();
    TileStreamerCore(const TileStreamerCore&) = delete;
    TileStreamerCore& operator=(const TileStreamerCore&) = delete;

    /// Wants the level-0 tiles around the camera: position in world metres, view direction
    /// (only x, z of either are used). See the header comment for the rule.
    void update(const glm::dvec3& camera, const glm::dvec3& forward);

    /// Wants exactly `wanted`, in that priority order (keys of any level in [0, kMaxLevel]);
    /// drops every tile that is neither wanted nor in `keep`. Neither span is kept after the
    /// call. Cost: O((wanted + keep) log + resident tiles).
    void update(std::span<const TileKey> wanted, std::span<const TileKey> keep = {});

    /// Takes the next finished tile that is still wanted; false when there is none.
    bool pop_finished(Finished& out);

    /// The tiles dropped since the last call that had been finished (the renderer frees them).
    std::vector<TileKey> take_dropped();

    /// The wanted set of the last update, in priority order.
    const std::vector<TileKey>& wanted() const;

    /// Whether `k` has been handed out by pop_finished and not dropped since: the `resident`
    /// test for drawn_tiles when every popped tile is uploaded at once. O(log tiles).
    bool resident(const TileKey& k) const;

    StreamerStats stats();

    /// The last build failure ("tile L<level> (x, z): message"), empty if none.
    const std::string& last_error() const;

    /// Blocks until every running request has finished (tests, shutdown).
    void wait_idle();

private:
    struct State;
    std::unique_ptr<State> s_;
};

/// The typed face: payloads of type Payload, built by `build` (thread-safe).
template <class Payload>
class TileStreamer {
public:
    using Builder = std::function<std::shared_ptr<const Payload>(TileKey)>;
    struct Finished {
        TileKey key;
        std::shared_ptr<const Payload> payload;
    };

    TileStreamer(StreamerOptions options, Builder build)
        : core_(options, [build = std::move(build)](TileKey k) -> TileStreamerCore::Payload { return build(k); }) {}

    void update(const glm::dvec3& camera, const glm::dvec3& forward) { core_.update(camera, forward); }
    void update(std::span<const TileKey> wanted, std::span<const TileKey> keep = {}) { core_.update(wanted, keep); }
    bool pop_finished(Finished& out) {
        TileStreamerCore::Finished f;
        if (!core_.pop_finished(f)) return false;
        out = {f.key, std::static_pointer_cast<const Payload>(std::move(f.payload))};
        return true;
    }
    std::vector<TileKey> take_dropped() { return core_.take_dropped(); }
    const std::vector<TileKey>& wanted() const { return core_.wanted(); }
    bool resident(const TileKey& k) const { return core_.resident(k); }
    StreamerStats stats() { return core_.stats(); }
    const std::string& last_error() const { return core_.last_error(); }
    void wait_idle() { core_.wait_idle(); }

private:
    TileStreamerCore core_;
};

} // namespace patchwork
