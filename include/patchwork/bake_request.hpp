// What a bake was asked for, recorded in the cache it wrote, so that a cache can say what it is
// missing: `cache info` and `cache verify` report it, `cache merge` reports it for the merged
// inputs and `--require-complete` refuses to merge an incomplete set (a shard that never ran, or
// was cancelled and not resubmitted).
#pragma once

#include "patchwork/region.hpp"
#include "patchwork/tile_coord.hpp"

#include <cstdint>
#include <span>
#include <string>
#include <vector>

namespace patchwork {

struct BakeRequest {
    TileRegion region;                 ///< in level-0 tiles, as given to `bake --region`
    int level_min = 0, level_max = 0;  ///< `bake --levels`, 0 <= level_min <= level_max <= kMaxLevel
    uint32_t shard_k = 0, shard_n = 1; ///< `bake --shard K/N`, 0 <= K < N

    bool operator==(const BakeRequest&) const = default;
    /// "region X0:X1,Z0:Z1 levels A:B" and " shard K/N" when sharded.
    std::string describe() const;
    /// Why the request is not valid (a damaged cache row), or an empty string when it is.
    std::string problem() const;
};

/// Shard k of n (0 <= k < n): a deterministic slice of any region, by a hash of the tile
/// coordinate, so n machines bake disjoint sets without talking to each other.
bool in_shard(TileKey c, uint32_t k, uint32_t n);
/// The k for which in_shard(c, k, n) holds (0 when n <= 1).
uint32_t shard_of(TileKey c, uint32_t n);

/// The level-`level` tiles overlapping a region of level-0 tiles, as a region of that level.
TileRegion level_region(const TileRegion& region, int level);

/// How much of one region was stored: the requests for the same region and levels split in the
/// same number of shards count as one, complete when every shard was asked for and every tile
/// of it is stored.
struct RequestCoverage {
    BakeRequest request;                  ///< shard_k is meaningless here; shard_n is the split
    std::vector<uint32_t> shards_missing; ///< shards of 0..shard_n-1 that no request names
    uint64_t tiles_expected = 0;          ///< tiles of the region in the shards asked for
    uint64_t tiles_missing = 0;           ///< of those, not stored
    uint64_t tiles_in_missing_shards = 0; ///< tiles of the shards nobody asked for
    std::vector<uint32_t> shards_incomplete; ///< shards asked for with tiles missing (a cancelled task)
    std::vector<TileKey> first_missing;   ///< up to 8 missing tiles, for messages

    bool complete() const { return shards_missing.empty() && tiles_missing == 0; }
    /// One line: what was asked for, and what is missing of it.
    std::string describe() const;
};

/// The coverage of every distinct region in `requests`, given the stored keys (ascending, as
/// TileCache::keys() returns them). Visits every tile of each region (at most 2^24 per bake).
std::vector<RequestCoverage> coverage(std::span<const BakeRequest> requests, std::span<const TileKey> stored);

} // namespace patchwork
