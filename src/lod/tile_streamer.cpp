#include "lod/tile_streamer.hpp"

#include <tbb/concurrent_queue.h>
#include <tbb/task_arena.h>
#include <tbb/task_group.h>

#include <algorithm>
#include <atomic>
#include <cassert>
#include <chrono>
#include <cmath>
#include <deque>
#include <list>
#include <map>
#include <utility>

namespace patchwork {

struct TileStreamerCore::State {
    struct Request {
        TileKey key;
        std::atomic<bool> cancelled{false};
    };
    struct Entry {
        std::shared_ptr<Request> request;  // while building
        Payload payload;                   // once finished
        bool delivered = false;            // handed out by pop_finished
    };
    struct Done {
        std::shared_ptr<Request> request;
        Payload payload;    // null: cancelled, or the build failed
        std::string error;  // the build's exception message, if it threw
    };

    State(StreamerOptions options, Builder build)
        : opt(options), build(std::move(build)), arena(options.threads > 0 ? options.threads : tbb::task_arena::automatic) {}

    StreamerOptions opt;
    Builder build;
    tbb::task_arena arena;
    tbb::task_group group;
    tbb::concurrent_queue<Done> done;
    std::map<TileKey, Entry> entries;
    std::deque<Finished> ready;
    std::vector<TileKey> wanted, dropped_out;
    std::list<Finished> lru;
    std::map<TileKey, std::list<Finished>::iterator> lru_index;
    size_t in_flight = 0;
    StreamerStats stats;
    std::string last_error;
    std::deque<std::chrono::steady_clock::time_point> built_at;

    // Moves finished work from the workers' queue into the main thread's state.
    void collect() {
        Done d;
        while (done.try_pop(d)) {
            --in_flight;
            if (!d.payload) {
                if (d.error.empty()) {
                    ++stats.cancelled;
                    continue;
                }
                // Failed: forget the request so that a later update asks again.
                ++stats.failed;
                last_error = describe(d.request->key) + ": " + d.error;
                auto it = entries.find(d.request->key);
                if (it != entries.end() && it->second.request == d.request) entries.erase(it);
                continue;
            }
            ++stats.generated;
            built_at.push_back(std::chrono::steady_clock::now());
            auto it = entries.find(d.request->key);
            if (it != entries.end() && it->second.request == d.request) {
                it->second.request.reset();
                it->second.payload = d.payload;
                ready.push_back({d.request->key, d.payload});
            } else {
                remember(d.request->key, d.payload);  // finished after it was dropped
            }
        }
    }

    // Drops every tile for which `gone(key)` holds: cancels its request, or moves it to the LRU.
    template <class Gone>
    void drop_if(const Gone& gone) {
        for (auto it = entries.begin(); it != entries.end();) {
            if (!gone(it->first)) {
                ++it;
                continue;
            }
            Entry& e = it->second;
            if (e.request) e.request->cancelled = true;  // a task that has not started skips its build
            if (e.payload) remember(it->first, e.payload);
            if (e.payload || e.delivered) dropped_out.push_back(it->first), ++stats.dropped;
            it = entries.erase(it);
        }
    }

    // Starts requests for `wanted` in order while fewer than max_in_flight run.
    void start_requests() {
        for (const TileKey& k : wanted) {
            if (in_flight >= opt.max_in_flight) break;
            auto [it, fresh] = entries.try_emplace(k);
            if (!fresh) continue;
            if (Payload cached = recall(k)) {
                it->second.payload = cached;
                ready.push_back({k, cached});
                ++stats.from_cache;
                continue;
            }
            auto req = std::make_shared<Request>();
            req->key = k;
            it->second.request = req;
            ++in_flight;
            arena.execute([&, req] {
                group.run([this, req] {
                    if (req->cancelled) {
                        done.push({req, nullptr, {}});
                        return;
                    }
                    // An exception must not escape a worker (task_group::wait would rethrow it in
                    // a destructor): it comes back as a failed request instead.
                    try {
                        done.push({req, build(req->key), {}});
                    } catch (const std::exception& e) {
                        done.push({req, nullptr, e.what()});
                    }
                });
            });
        }
        stats.wanted = wanted.size();
    }

    void remember(TileKey k, Payload p) {
        if (opt.lru_tiles == 0) return;
        if (auto it = lru_index.find(k); it != lru_index.end()) lru.erase(it->second);
        lru.push_front({k, std::move(p)});
        lru_index[k] = lru.begin();
        while (lru.size() > opt.lru_tiles) {
            lru_index.erase(lru.back().key);
            lru.pop_back();
        }
    }

    Payload recall(TileKey k) {
        auto it = lru_index.find(k);
        if (it == lru_index.end()) return nullptr;
        Payload p = it->second->payload;
        lru.erase(it->second);
        lru_index.erase(it);
        return p;
    }
};

TileStreamerCore::TileStreamerCore(StreamerOptions options, Builder build)
    : s_(std::make_unique<State>(options, std::move(build))) {}

TileStreamerCore::~TileStreamerCore() {
    for (auto& [k, e] : s_->entries)
        if (e.request) e.request->cancelled = true;
    s_->arena.execute([&] { s_->group.wait(); });
}

void TileStreamerCore::update(const glm::dvec3& camera, const glm::dvec3& forward) {
    State& s = *s_;
    s.collect();
    const double size = s.opt.tile_size_m;
    const double r = s.opt.load_radius_m, drop = s.opt.load_radius_m + s.opt.drop_margin_m;
    // Centre of a key of any level, so keys left by update(wanted, keep) are measured too.
    const auto centre_distance = [&](TileKey k) {
        const TileCoord a = k.first_level0();
        const double half = 0.5 * static_cast<double>(k.span());
        return std::hypot((static_cast<double>(a.x) + half) * size - camera.x, (static_cast<double>(a.z) + half) * size - camera.z);
    };
    s.drop_if([&](TileKey k) { return centre_distance(k) > drop; });
    // The wanted set, in priority order.
    s.wanted.clear();
    const int64_t x0 = static_cast<int64_t>(std::floor((camera.x - r) / size)), x1 = static_cast<int64_t>(std::floor((camera.x + r) / size));
    const int64_t z0 = static_cast<int64_t>(std::floor((camera.z - r) / size)), z1 = static_cast<int64_t>(std::floor((camera.z + r) / size));
    for (int64_t z = z0; z <= z1; ++z)
        for (int64_t x = x0; x <= x1; ++x)
            if (centre_distance({0, x, z}) <= r) s.wanted.push_back({0, x, z});
    const double fl = std::hypot(forward.x, forward.z);
    const double fx = fl > 0 ? forward.x / fl : 0.0, fz = fl > 0 ? forward.z / fl : 0.0;
    const auto priority = [&](TileKey c) {
        const double dx = (static_cast<double>(c.x) + 0.5) * size - camera.x, dz = (static_cast<double>(c.z) + 0.5) * size - camera.z;
        const double d = std::hypot(dx, dz);
        const double facing = d > 0 ? (dx * fx + dz * fz) / d : 1.0;  // 1 ahead, -1 behind
        return d * (1.25 - 0.5 * facing);  // in view first, then nearest
    };
    std::sort(s.wanted.begin(), s.wanted.end(), [&](TileKey a, TileKey b) {
        const double pa = priority(a), pb = priority(b);
        return pa != pb ? pa < pb : a < b;
    });
    s.start_requests();
}

void TileStreamerCore::update(std::span<const TileKey> wanted, std::span<const TileKey> keep) {
    State& s = *s_;
    s.collect();
    std::vector<TileKey> wanted_sorted(wanted.begin(), wanted.end()), keep_sorted(keep.begin(), keep.end());
    std::sort(wanted_sorted.begin(), wanted_sorted.end());
    wanted_sorted.erase(std::unique(wanted_sorted.begin(), wanted_sorted.end()), wanted_sorted.end());
    std::sort(keep_sorted.begin(), keep_sorted.end());
    s.drop_if([&](TileKey k) {
        return !std::binary_search(wanted_sorted.begin(), wanted_sorted.end(), k) && !std::binary_search(keep_sorted.begin(), keep_sorted.end(), k);
    });
    // The list as given, first occurrences only.
    s.wanted.clear();
    s.wanted.reserve(wanted_sorted.size());
    std::vector<bool> seen(wanted_sorted.size(), false);
    for (const TileKey& k : wanted) {
        assert(k.level >= 0 && k.level <= kMaxLevel && "TileStreamer::update: a key's level must be in [0, kMaxLevel]");
        const size_t i = static_cast<size_t>(std::lower_bound(wanted_sorted.begin(), wanted_sorted.end(), k) - wanted_sorted.begin());
        if (!seen[i]) seen[i] = true, s.wanted.push_back(k);
    }
    s.start_requests();
}

bool TileStreamerCore::pop_finished(Finished& out) {
    State& s = *s_;
    s.collect();
    while (!s.ready.empty()) {
        out = s.ready.front();
        s.ready.pop_front();
        auto it = s.entries.find(out.key);
        if (it == s.entries.end() || it->second.payload != out.payload) continue;  // dropped meanwhile
        it->second.delivered = true;
        return true;
    }
    return false;
}

std::vector<TileKey> TileStreamerCore::take_dropped() { return std::exchange(s_->dropped_out, {}); }

const std::vector<TileKey>& TileStreamerCore::wanted() const { return s_->wanted; }

bool TileStreamerCore::resident(const TileKey& k) const {
    auto it = s_->entries.find(k);
    return it != s_->entries.end() && it->second.delivered;
}

StreamerStats TileStreamerCore::stats() {
    State& s = *s_;
    s.collect();
    StreamerStats out = s.stats;
    out.in_flight = s.in_flight;
    out.ready = s.ready.size();
    out.cached = s.lru.size();
    out.resident = 0;
    for (const auto& [k, e] : s.entries) out.resident += e.delivered;
    const auto now = std::chrono::steady_clock::now();
    while (!s.built_at.empty() && now - s.built_at.front() > std::chrono::seconds(2)) s.built_at.pop_front();
    out.tiles_per_s = static_cast<double>(s.built_at.size()) / 2.0;
    return out;
}

const std::string& TileStreamerCore::last_error() const { return s_->last_error; }

void TileStreamerCore::wait_idle() {
    s_->arena.execute([&] { s_->group.wait(); });
    s_->collect();
}

} // namespace patchwork
