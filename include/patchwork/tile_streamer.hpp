// TileStreamer: which tiles the viewer needs around the camera, built on worker threads
// (DESIGN.md §6). Plain C++: no GL, tested without a window.
//
// Each update(camera, forward):
//  * the wanted set is every tile whose centre lies within load_radius_m of the camera (in
//    x, z), ordered nearest first with tiles in front of the camera ahead of those behind;
//  * tiles beyond load_radius_m + drop_margin_m are dropped (the margin is hysteresis: a
//    camera wobbling on the edge does not reload a tile every frame): a request not started yet
//    is cancelled, a finished tile moves to an LRU of recently dropped tiles;
//  * new requests start in priority order while fewer than max_in_flight are running; a tile
//    still in the LRU comes back from there without being rebuilt.
// Finished tiles come back through a concurrent queue; the main thread takes them with
// pop_finished (and decides how many to upload per frame). Memory is bounded: wanted tiles
// within the radius, max_in_flight requests, the LRU's capacity.
//
// The payload is whatever `build` makes from a coordinate (the viewer adds cloud meshes to a
// Tile); it must be safe to call from several threads at once.
#pragma once

#include "patchwork/tile_coord.hpp"

#include <tbb/concurrent_queue.h>
#include <tbb/task_arena.h>
#include <tbb/task_group.h>

#include <glm/vec3.hpp>

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cmath>
#include <deque>
#include <functional>
#include <list>
#include <map>
#include <memory>
#include <vector>

namespace patchwork {

struct StreamerOptions {
    double tile_size_m = 256.0;   ///< the world's tile size (> 0)
    double load_radius_m = 1200;  ///< tiles whose centre is nearer are wanted (> 0)
    double drop_margin_m = 300;   ///< tiles are dropped beyond load_radius_m + this (>= 0)
    size_t max_in_flight = 8;     ///< requests running at once (>= 1)
    size_t lru_tiles = 64;        ///< recently dropped tiles kept for a quick return
    int threads = 0;              ///< worker threads (0: one per core, leaving the main thread free to render)
};

struct StreamerStats {
    size_t wanted = 0;          ///< tiles in the wanted set
    size_t resident = 0;        ///< tiles handed to the caller and not dropped
    size_t in_flight = 0;       ///< requests running or queued on workers
    size_t ready = 0;           ///< finished, waiting for pop_finished
    size_t cached = 0;          ///< in the LRU
    uint64_t generated = 0;     ///< tiles built since the start
    uint64_t dropped = 0;       ///< tiles dropped since the start
    uint64_t cancelled = 0;     ///< requests cancelled before they started
    uint64_t from_cache = 0;    ///< tiles that came back from the LRU
    double tiles_per_s = 0.0;   ///< built per second over the last two seconds
};

template <class Payload>
class TileStreamer {
public:
    using Builder = std::function<std::shared_ptr<const Payload>(TileCoord)>;
    struct Finished {
        TileCoord coord;
        std::shared_ptr<const Payload> payload;
    };

    TileStreamer(StreamerOptions options, Builder build)
        : opt_(options), build_(std::move(build)),
          arena_(options.threads > 0 ? options.threads : tbb::task_arena::automatic) {}

    ~TileStreamer() {
        for (auto& [c, st] : state_)
            if (st.request) st.request->cancelled = true;
        arena_.execute([&] { group_.wait(); });
    }
    TileStreamer(const TileStreamer&) = delete;
    TileStreamer& operator=(const TileStreamer&) = delete;

    /// Camera position in world metres and its view direction (only x, z are used).
    void update(const glm::dvec3& camera, const glm::dvec3& forward) {
        collect();
        const double s = opt_.tile_size_m;
        const double r = opt_.load_radius_m, drop = opt_.load_radius_m + opt_.drop_margin_m;
        const auto centre_distance = [&](TileCoord c) {
            return std::hypot((static_cast<double>(c.x) + 0.5) * s - camera.x, (static_cast<double>(c.z) + 0.5) * s - camera.z);
        };
        // Drop what is too far.
        for (auto it = state_.begin(); it != state_.end();) {
            if (centre_distance(it->first) <= drop) {
                ++it;
                continue;
            }
            State& st = it->second;
            if (st.request) {
                st.request->cancelled = true;  // a task that has not started skips its build
            }
            if (st.payload) remember(it->first, st.payload);
            if (st.payload || st.delivered) dropped_out_.push_back(it->first), ++stats_.dropped;
            it = state_.erase(it);
        }
        // The wanted set, in priority order.
        wanted_.clear();
        const int64_t x0 = static_cast<int64_t>(std::floor((camera.x - r) / s)), x1 = static_cast<int64_t>(std::floor((camera.x + r) / s));
        const int64_t z0 = static_cast<int64_t>(std::floor((camera.z - r) / s)), z1 = static_cast<int64_t>(std::floor((camera.z + r) / s));
        for (int64_t z = z0; z <= z1; ++z)
            for (int64_t x = x0; x <= x1; ++x)
                if (centre_distance({x, z}) <= r) wanted_.push_back({x, z});
        const double fl = std::hypot(forward.x, forward.z);
        const double fx = fl > 0 ? forward.x / fl : 0.0, fz = fl > 0 ? forward.z / fl : 0.0;
        const auto priority = [&](TileCoord c) {
            const double dx = (static_cast<double>(c.x) + 0.5) * s - camera.x, dz = (static_cast<double>(c.z) + 0.5) * s - camera.z;
            const double d = std::hypot(dx, dz);
            const double facing = d > 0 ? (dx * fx + dz * fz) / d : 1.0;  // 1 ahead, -1 behind
            return d * (1.25 - 0.5 * facing);  // in view first, then nearest
        };
        std::sort(wanted_.begin(), wanted_.end(), [&](TileCoord a, TileCoord b) {
            const double pa = priority(a), pb = priority(b);
            return pa != pb ? pa < pb : a < b;
        });
        // Start requests.
        for (TileCoord c : wanted_) {
            if (in_flight_ >= opt_.max_in_flight) break;
            auto [it, fresh] = state_.try_emplace(c);
            if (!fresh) continue;
            if (auto cached = recall(c)) {
                it->second.payload = cached;
                ready_.push_back({c, cached});
                ++stats_.from_cache;
                continue;
            }
            auto req = std::make_shared<Request>();
            req->coord = c;
            it->second.request = req;
            ++in_flight_;
            arena_.execute([&, req] {
                group_.run([this, req] {
                    if (req->cancelled) {
                        done_.push({req, nullptr});
                        return;
                    }
                    done_.push({req, build_(req->coord)});
                });
            });
        }
        stats_.wanted = wanted_.size();
    }

    /// Takes the next finished tile that is still wanted; false when there is none.
    bool pop_finished(Finished& out) {
        collect();
        while (!ready_.empty()) {
            out = ready_.front();
            ready_.pop_front();
            auto it = state_.find(out.coord);
            if (it == state_.end() || it->second.payload != out.payload) continue;  // dropped meanwhile
            it->second.delivered = true;
            return true;
        }
        return false;
    }

    /// The tiles dropped since the last call that had been finished (the renderer frees them).
    std::vector<TileCoord> take_dropped() { return std::exchange(dropped_out_, {}); }

    /// The wanted set of the last update, in priority order.
    const std::vector<TileCoord>& wanted() const { return wanted_; }

    StreamerStats stats() {
        collect();
        StreamerStats s = stats_;
        s.in_flight = in_flight_;
        s.ready = ready_.size();
        s.cached = lru_.size();
        s.resident = 0;
        for (const auto& [c, st] : state_) s.resident += st.delivered;
        const auto now = std::chrono::steady_clock::now();
        while (!built_at_.empty() && now - built_at_.front() > std::chrono::seconds(2)) built_at_.pop_front();
        s.tiles_per_s = static_cast<double>(built_at_.size()) / 2.0;
        return s;
    }

    /// Blocks until every running request has finished (tests, shutdown).
    void wait_idle() {
        arena_.execute([&] { group_.wait(); });
        collect();
    }

private:
    struct Request {
        TileCoord coord;
        std::atomic<bool> cancelled{false};
    };
    struct State {
        std::shared_ptr<Request> request;        // while building
        std::shared_ptr<const Payload> payload;  // once finished
        bool delivered = false;                  // handed out by pop_finished
    };
    struct Done {
        std::shared_ptr<Request> request;
        std::shared_ptr<const Payload> payload;  // null: cancelled
    };

    // Moves finished work from the workers' queue into the main thread's state.
    void collect() {
        Done d;
        while (done_.try_pop(d)) {
            --in_flight_;
            if (!d.payload) {
                ++stats_.cancelled;
                continue;
            }
            ++stats_.generated;
            built_at_.push_back(std::chrono::steady_clock::now());
            auto it = state_.find(d.request->coord);
            if (it != state_.end() && it->second.request == d.request) {
                it->second.request.reset();
                it->second.payload = d.payload;
                ready_.push_back({d.request->coord, d.payload});
            } else {
                remember(d.request->coord, d.payload);  // finished after it was dropped
            }
        }
    }
    void remember(TileCoord c, std::shared_ptr<const Payload> p) {
        if (opt_.lru_tiles == 0) return;
        if (auto it = lru_index_.find(c); it != lru_index_.end()) lru_.erase(it->second);
        lru_.push_front({c, std::move(p)});
        lru_index_[c] = lru_.begin();
        while (lru_.size() > opt_.lru_tiles) {
            lru_index_.erase(lru_.back().coord);
            lru_.pop_back();
        }
    }
    std::shared_ptr<const Payload> recall(TileCoord c) {
        auto it = lru_index_.find(c);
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
    std::map<TileCoord, State> state_;
    std::deque<Finished> ready_;
    std::vector<TileCoord> wanted_, dropped_out_;
    std::list<Finished> lru_;
    std::map<TileCoord, typename std::list<Finished>::iterator> lru_index_;
    size_t in_flight_ = 0;
    StreamerStats stats_;
    std::deque<std::chrono::steady_clock::time_point> built_at_;
};

} // namespace patchwork
