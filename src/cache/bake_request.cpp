#include "patchwork/bake_request.hpp"

#include "patchwork/hash.hpp"

#include <algorithm>
#include <map>
#include <set>
#include <tuple>

namespace patchwork {

std::string BakeRequest::describe() const {
    std::string s = "region " + to_string(region) + " levels " + std::to_string(level_min) + ":" + std::to_string(level_max);
    if (shard_n > 1) s += " shard " + std::to_string(shard_k) + "/" + std::to_string(shard_n);
    return s;
}

std::string BakeRequest::problem() const {
    if (std::string why = region_problem(region); !why.empty()) return why;
    if (level_min < 0 || level_max > kMaxLevel || level_min > level_max)
        return "levels " + std::to_string(level_min) + ":" + std::to_string(level_max) + " outside 0 <= A <= B <= " + std::to_string(kMaxLevel);
    if (shard_n == 0 || shard_k >= shard_n) return "shard " + std::to_string(shard_k) + "/" + std::to_string(shard_n) + " is not K/N with K < N";
    return {};
}

// Independent of the world seed, so a shard is the same slice for every world.
uint32_t shard_of(TileKey c, uint32_t n) {
    return n > 1 ? static_cast<uint32_t>(hash_coords(0x5348415244ull, HashPurpose::InteriorSample, c.x, c.z, c.level) % n) : 0;
}

bool in_shard(TileKey c, uint32_t k, uint32_t n) { return shard_of(c, n) == k || n <= 1; }

TileRegion level_region(const TileRegion& region, int level) {
    return {TileKey::floor_shift(region.x0, level), TileKey::floor_shift(region.x1, level), TileKey::floor_shift(region.z0, level),
            TileKey::floor_shift(region.z1, level)};
}

std::string RequestCoverage::describe() const {
    std::string s = "region " + to_string(request.region) + " levels " + std::to_string(request.level_min) + ":" +
                    std::to_string(request.level_max);
    if (request.shard_n > 1) s += " in " + std::to_string(request.shard_n) + " shards";
    s += ": " + std::to_string(tiles_expected - tiles_missing) + " of " + std::to_string(tiles_expected) + " tiles";
    if (request.shard_n > 1)
        s += " (" + std::to_string(request.shard_n - shards_missing.size()) + " of " + std::to_string(request.shard_n) + " shards run)";
    if (complete()) return s + ", complete";
    if (!shards_missing.empty()) {
        s += "; shards missing:";
        for (size_t k = 0; k < shards_missing.size(); ++k) s += (k ? ", " : " ") + std::to_string(shards_missing[k]);
        s += " (" + std::to_string(tiles_in_missing_shards) + " tiles)";
    }
    if (tiles_missing) {
        s += "; " + std::to_string(tiles_missing) + " tiles missing";
        if (!shards_incomplete.empty()) {
            s += shards_incomplete.size() == 1 ? " in shard" : " in shards";
            for (size_t k = 0; k < shards_incomplete.size(); ++k) s += (k ? ", " : " ") + std::to_string(shards_incomplete[k]);
        }
        s += ", e.g.";
        for (size_t k = 0; k < first_missing.size(); ++k)
            s += std::string(k ? ", " : " ") + "L" + std::to_string(first_missing[k].level) + " (" + std::to_string(first_missing[k].x) + ", " +
                 std::to_string(first_missing[k].z) + ")";
    }
    return s;
}

std::vector<RequestCoverage> coverage(std::span<const BakeRequest> requests, std::span<const TileKey> stored) {
    // Group by what was asked for as a whole: the region, the levels, the number of shards.
    using Group = std::tuple<int64_t, int64_t, int64_t, int64_t, int, int, uint32_t>;
    std::map<Group, std::set<uint32_t>> groups;
    for (const BakeRequest& r : requests)
        groups[{r.region.x0, r.region.x1, r.region.z0, r.region.z1, r.level_min, r.level_max, r.shard_n}].insert(r.shard_k);
    std::vector<RequestCoverage> out;
    for (const auto& [g, shards] : groups) {
        RequestCoverage c;
        std::set<uint32_t> incomplete;
        BakeRequest& r = c.request;
        std::tie(r.region.x0, r.region.x1, r.region.z0, r.region.z1, r.level_min, r.level_max, r.shard_n) = g;
        for (uint32_t k = 0; k < r.shard_n; ++k)
            if (!shards.count(k)) c.shards_missing.push_back(k);
        for (int level = r.level_min; level <= r.level_max; ++level) {
            const TileRegion lr = level_region(r.region, level);
            for (int64_t z = lr.z0; z <= lr.z1; ++z)
                for (int64_t x = lr.x0; x <= lr.x1; ++x) {
                    const TileKey key(level, x, z);
                    const uint32_t shard = shard_of(key, r.shard_n);
                    if (!shards.count(shard)) {
                        ++c.tiles_in_missing_shards;
                        continue;
                    }
                    ++c.tiles_expected;
                    if (std::binary_search(stored.begin(), stored.end(), key)) continue;
                    ++c.tiles_missing;
                    incomplete.insert(shard);
                    if (c.first_missing.size() < 8) c.first_missing.push_back(key);
                }
        }
        if (r.shard_n > 1) c.shards_incomplete.assign(incomplete.begin(), incomplete.end());
        out.push_back(std::move(c));
    }
    return out;
}

} // namespace patchwork
