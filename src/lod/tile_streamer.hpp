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
// The payload is whatever `build` makes from a key (the viewer adds cloud meshes to a Tile); it
// must be safe to call from several threads at once. All other members are for one thread.
#pragma once

#include "patchwork/tile_coord.hpp"

#include <tbb/concurrent_queue.h>
#include <tbb/task_arena.h>
#include <tbb/task_group.h>

#include <glm/vec3.hpp>

#include <algorithm>
#include <atomic>
#include <cassert>
#include <chrono>
#include <cmath>
#include <deque>
#include <functional>
#include <list>
#include <map>
#include <memory>
#include <span>
#include <utility>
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

template <class Payload>
class TileStreamer {
public:
    using Builder = std::function<std::shared_ptr<const Payload>(TileKey)>;
    struct Finished {
        TileKey key;
        std::shared_ptr<const Payload> payload;
    };

    TileStreamer(StreamerOptions options, Builder build)
        : opt_(options), build_(std::move(build)),
          arena_(options.threads > 0 ? options.threads : tbb::task_arena::automatic) {}

    ~TileStreamer() {
        for (auto& [k, st] : state_)
            if (st.request) st.request->cancelled = true;
        arena_.execute([&] { group_.wait(); });
    }
    TileStreamer(const TileStreamer&) = delete;
    TileStreamer& operator=(const TileStreamer&) = delete;

    /// Wants the level-0 tiles around the camera: position in world metres, view direction
    /// (only x, z of either are used). See the header comment for the rule.
    void update(const glm::dvec3& camera, const glm::dvec3& forward) {
        collect();
        const double s = opt_.tile_size_m;
        const double r = opt_.load_radius_m, drop = opt_.load_radius_m + opt_.drop_margin_m;
        // Centre of a key of any level, so keys left by update(wanted, keep) are measured too.
        const auto centre_distance = [&](TileKey k) {
            const TileCoord a = k.first_level0();
            const double half = 0.5 * static_cast<double>(k.span());
            return std::hypot((static_cast<double>(a.x) + half) * s - camera.x, (static_cast<double>(a.z) + half) * s - camera.z);
        };
        drop_if([&](TileKey k) { return centre_distance(k) > drop; });
        // The wanted set, in priority order.
        wanted_.clear();
        const int64_t x0 = static_cast<int64_t>(std::floor((camera.x - r) / s)), x1 = static_cast<int64_t>(std::floor((camera.x + r) / s));
        const int64_t z0 = static_cast<int64_t>(std::floor((camera.z - r) / s)), z1 = static_cast<int64_t>(std::floor((camera.z + r) / s));
        for (int64_t z = z0; z <= z1; ++z)
            for (int64_t x = x0; x <= x1; ++x)
                if (centre_distance({0, x, z}) <= r) wanted_.push_back({0, x, z});
        const double fl = std::hypot(forward.x, forward.z);
        const double fx = fl > 0 ? forward.x / fl : 0.0, fz = fl > 0 ? forward.z / fl : 0.0;
        const auto priority = [&](TileKey c) {
            const double dx = (static_cast<double>(c.x) + 0.5) * s - camera.x, dz = (static_cast<double>(c.z) + 0.5) * s - camera.z;
            const double d = std::hypot(dx, dz);
            const double facing = d > 0 ? (dx * fx + dz * fz) / d : 1.0;  // 1 ahead, -1 behind
            return d * (1.25 - 0.5 * facing);  // in view first, then nearest
        };
        std::sort(wanted_.begin(), wanted_.end(), [&](TileKey a, TileKey b) {
            const double pa = priority(a), pb = priority(b);
            return pa != pb ? pa < pb : a < b;
        });
        start_requests();
    }

    /// Wants exactly `wanted`, in that priority order (keys of any level in [0, kMaxLevel]);
    /// drops every tile that is neither wanted nor in `keep`. Neither span is kept after the
    /// call. Cost: O((wanted + keep) log + resident tiles).
    void update(std::span<const TileKey> wanted, std::span<const TileKey> keep = {}) {
        collect();
        std::vector<TileKey> wanted_sorted(wanted.begin(), wanted.end()), keep_sorted(keep.begin(), keep.end());
        std::sort(wanted_sorted.begin(), wanted_sorted.end());
        wanted_sorted.erase(std::unique(wanted_sorted.begin(), wanted_sorted.end()), wanted_sorted.end());
        std::sort(keep_sorted.begin(), keep_sorted.end());
        drop_if([&](TileKey k) {
            return !std::binary_search(wanted_sorted.begin(), wanted_sorted.end(), k) && !std::binary_search(keep_sorted.begin(), keep_sorted.end(), k);
        });
        // The list as given, first occurrences only.
        wanted_.clear();
        wanted_.reserve(wanted_sorted.size());
        std::vector<bool> seen(wanted_sorted.size(), false);
        for (const TileKey& k : wanted) {
            assert(k.level >= 0 && k.level <= kMaxLevel && "TileStreamer::update: a key's level must be in [0, kMaxLevel]");
            const size_t i = static_cast<size_t>(std::lower_bound(wanted_sorted.begin(), wanted_sorted.end(), k) - wanted_sorted.begin());
            if (!seen[i]) seen[i] = true, wanted_.push_back(k);
        }
        start_requests();
    }

    /// Takes the next finished tile that is still wanted; false when there is none.
    bool pop_finished(Finished& out) {
        collect();
        while (!ready_.empty()) {
            out = ready_.front();
            ready_.pop_front();
            auto it = state_.find(out.key);
            if (it == state_.end() || it->second.payload != out.payload) continue;  // dropped meanwhile
            it->second.delivered = true;
            return true;
        }
        return false;
    }

    /// The tiles dropped since the last call that had been finished (the renderer frees them).
    std::vector<TileKey> take_dropped() { return std::exchange(dropped_out_, {}); }

    /// The wanted set of the last update, in priority order.
    const std::vector<TileKey>& wanted() const { return wanted_; }

    /// Whether `k` has been handed out by pop_finished and not dropped since: the `resident`
    /// test for drawn_tiles when every popped tile is uploaded at once. O(log tiles).
    bool resident(const TileKey& k) const {
        auto it = state_.find(k);
        return it != state_.end() && it->second.delivered;
    }

    StreamerStats stats() {
        collect();
        StreamerStats s = stats_;
        s.in_flight = in_flight_;
        s.ready = ready_.size();
        s.cached = lru_.size();
        s.resident = 0;
        for (const auto& [k, st] : state_) s.resident += st.delivered;
        const auto now = std::chrono::steady_clock::now();
        while (!built_at_.empty() && now - built_at_.front() > std::chrono::seconds(2)) built_at_.pop_front();
        s.tiles_per_s = static_cast<double>(built_at_.size()) / 2.0;
        return s;
    }

    /// The last build failure ("tile L<level> (x, z): message"), empty if none.
    const std::string& last_error() const { return last_error_; }

    /// Blocks until every running request has finished (tests, shutdown).
    void wait_idle() {
        arena_.execute([&] { group_.wait(); });
        collect();
    }

private:
    struct Request {
        TileKey key;
        std::atomic<bool> cancelled{false};
    };
    struct State {
        std::shared_ptr<Request> request;        // while building
        std::shared_ptr<const Payload> payload;  // once finished
        bool delivered = false;                  // handed out by pop_finished
    };
    struct Done {
        std::shared_ptr<Request> request;
        std::shared_ptr<const Payload> payload;  // null: cancelled, or the build failed
        std::string error;                       // the build's exception message, if it threw
    };

    // Moves finished work from the workers' queue into the main thread's state.
    void collect() {
        Done d;
        while (done_.try_pop(d)) {
            --in_flight_;
            if (!d.payload) {
                if (d.error.empty()) {
                    ++stats_.cancelled;
                    continue;
                }
                // Failed: forget the request so that a later update asks again.
                ++stats_.failed;
                last_error_ = describe_key(d.request->key) + ": " + d.error;
                auto it = state_.find(d.request->key);
                if (it != state_.end() && it->second.request == d.request) state_.erase(it);
                continue;
            }
            ++stats_.generated;
            built_at_.push_back(std::chrono::steady_clock::now());
            auto it = state_.find(d.request->key);
            if (it != state_.end() && it->second.request == d.request) {
                it->second.request.reset();
                it->second.payload = d.payload;
                ready_.push_back({d.request->key, d.payload});
            } else {
                remember(d.request->key, d.payload);  // finished after it was dropped
            }
        }
    }

    // Drops every tile for which `gone(key)` holds: cancels its request, or moves it to the LRU.
    template <class Gone>
    void drop_if(const Gone& gone) {
        for (auto it = state_.begin(); it != state_.end();) {
            if (!gone(it->first)) {
                ++it;
                continue;
            }
            State& st = it->second;
            if (st.request) st.request->cancelled = true;  // a task that has not started skips its build
            if (st.payload) remember(it->first, st.payload);
            if (st.payload || st.delivered) dropped_out_.push_back(it->first), ++stats_.dropped;
            it = state_.erase(it);
        }
    }

    // Starts requests for wanted_ in order while fewer than max_in_flight run.
    void start_requests() {
        for (const TileKey& k : wanted_) {
            if (in_flight_ >= opt_.max_in_flight) break;
            auto [it, fresh] = state_.try_emplace(k);
            if (!fresh) continue;
            if (auto cached = recall(k)) {
                it->second.payload = cached;
                ready_.push_back({k, cached});
                ++stats_.from_cache;
                continue;
            }
            auto req = std::make_shared<Request>();
            req->key = k;
            it->second.request = req;
            ++in_flight_;
            arena_.execute([&, req] {
                group_.run([this, req] {
                    if (req->cancelled) {
                        done_.push({req, nullptr, {}});
                        return;
                    }
                    // An exception must not escape a worker (task_group::wait would rethrow it in
                    // a destructor): it comes back as a failed request instead.
                    try {
                        done_.push({req, build_(req->key), {}});
                    } catch (const std::exception& e) {
                        done_.push({req, nullptr, e.what()});
                    }
                });
            });
        }
        stats_.wanted = wanted_.size();
    }
    void remember(TileKey k, std::shared_ptr<const Payload> p) {
        if (opt_.lru_tiles == 0) return;
        if (auto it = lru_index_.find(k); it != lru_index_.end()) lru_.erase(it->second);
        lru_.push_front({k, std::move(p)});
        lru_index_[k] = lru_.begin();
        while (lru_.size() > opt_.lru_tiles) {
            lru_index_.erase(lru_.back().key);
            lru_.pop_back();
        }
    }
    std::shared_ptr<const Payload> recall(TileKey k) {
        auto it = lru_index_.find(k);
        if (it == lru_index_.end()) return nullptr;
        auto p = it->second->payload;
        lru_.erase(it->second);
        lru_index_.erase(it);
        return p;
    }

    StreamerOptions opt_;
    Builder build_;
    tbb::task_arena arena_;
    tbb::task_group group_;
    tbb::concurrent_queue<Done> done_;
    std::map<TileKey, State> state_;
    std::deque<Finished> ready_;
    std::vector<TileKey> wanted_, dropped_out_;
    std::list<Finished> lru_;
    std::map<TileKey, typename std::list<Finished>::iterator> lru_index_;
    size_t in_flight_ = 0;
    StreamerStats stats_;
    std::string last_error_;
    static std::string describe_key(const TileKey& k) {
        return "tile L" + std::to_string(k.level) + " (" + std::to_string(k.x) + ", " + std::to_string(k.z) + ")";
    }
    std::deque<std::chrono::steady_clock::time_point> built_at_;
};

} // namespace patchwork
