#include "lod/stitch_scheduler.hpp"

#include "lod/lod_stitch.hpp"

#include <tbb/concurrent_queue.h>
#include <tbb/task_group.h>

#include <algorithm>
#include <map>

namespace patchwork {

std::vector<TileKey> touching_tiles(TileKey k, const std::set<TileKey>& drawn) {
    const int64_t s = k.span();
    const TileCoord c = k.first_level0();
    const int64_t q1 = s / 4, q3 = (3 * s) / 4;
    const TileCoord probes[12] = {{c.x + q1, c.z - 1}, {c.x + q3, c.z - 1}, {c.x + q1, c.z + s}, {c.x + q3, c.z + s},
                                  {c.x - 1, c.z + q1}, {c.x - 1, c.z + q3}, {c.x + s, c.z + q1}, {c.x + s, c.z + q3},
                                  {c.x - 1, c.z - 1},  {c.x + s, c.z - 1},  {c.x - 1, c.z + s},  {c.x + s, c.z + s}};
    std::vector<TileKey> out;
    for (const TileCoord& p : probes)
        for (int level = 0; level <= kMaxLevel; ++level) {
            const TileKey a{level, TileKey::floor_shift(p.x, level), TileKey::floor_shift(p.z, level)};
            if (drawn.count(a)) {
                out.push_back(a);
                break;
            }
        }
    std::sort(out.begin(), out.end());
    out.erase(std::unique(out.begin(), out.end()), out.end());
    return out;
}

struct StitchScheduler::State {
    WorldParams params;
    Prepare prepare;
    std::vector<TileKey> around_of;                 // the drawn set `around` was worked out for
    std::map<TileKey, std::vector<TileKey>> around; // each drawn tile's touching drawn tiles
    std::map<TileKey, std::vector<TileKey>> accepted, pending;
    tbb::task_group workers;
    tbb::concurrent_queue<StitchedTerrain> done;
    size_t started = 0;
};

StitchScheduler::StitchScheduler(const WorldParams& params, Prepare prepare) : s_(std::make_unique<State>()) {
    s_->params = params;
    s_->prepare = std::move(prepare);
}

StitchScheduler::~StitchScheduler() { s_->workers.wait(); }

void StitchScheduler::update(std::span<const TileKey> drawn, const TileOf& tile_of) {
    State& s = *s_;
    if (!std::equal(drawn.begin(), drawn.end(), s.around_of.begin(), s.around_of.end())) {
        const std::set<TileKey> drawn_set(drawn.begin(), drawn.end());
        s.around.clear();
        for (const TileKey& k : drawn) s.around[k] = touching_tiles(k, drawn_set);
        s.around_of.assign(drawn.begin(), drawn.end());
    }
    for (const TileKey& k : drawn) {
        const std::vector<TileKey>& around = s.around[k];
        const auto done = s.accepted.find(k);
        const auto asked = s.pending.find(k);
        if ((done != s.accepted.end() && done->second == around) || (asked != s.pending.end() && asked->second == around)) continue;
        std::vector<std::shared_ptr<const Tile>> group{tile_of(k)};
        for (const TileKey& a : around) group.push_back(tile_of(a));
        s.pending[k] = around;
        ++s.started;
        s.workers.run([&s, k, around, group = std::move(group)] {
            StitchedTerrain r{k, around, nullptr, {}};
            try {
                std::vector<const Tile*> tiles;
                for (const auto& g : group) tiles.push_back(g.get());
                std::vector<uint8_t> targets(tiles.size(), 0);
                targets[0] = 1;
                std::vector<TileMesh> mesh = stitch_terrain(s.params, tiles, nullptr, targets);
                r.prepared = s.prepare(std::move(mesh[0]));
            } catch (const std::exception& e) {
                r.error = e.what();
            }
            s.done.push(std::move(r));
        });
    }
}

bool StitchScheduler::pop(StitchedTerrain& out) {
    State& s = *s_;
    while (s.done.try_pop(out)) {
        const auto p = s.pending.find(out.key);
        if (p != s.pending.end() && p->second == out.around) s.pending.erase(p);
        if (!out.error.empty()) return true;
        const auto a = s.around.find(out.key);
        if (a != s.around.end() && a->second == out.around) return true;
    }
    return false;
}

void StitchScheduler::accept(const StitchedTerrain& result) { s_->accepted[result.key] = result.around; }

void StitchScheduler::forget(TileKey key) { s_->accepted.erase(key); }

void StitchScheduler::wait() { s_->workers.wait(); }

const std::vector<TileKey>* StitchScheduler::neighbourhood(TileKey key) const {
    const auto a = s_->around.find(key);
    return a == s_->around.end() ? nullptr : &a->second;
}

size_t StitchScheduler::jobs_started() const { return s_->started; }

} // namespace patchwork
