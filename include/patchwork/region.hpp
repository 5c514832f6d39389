// Regions: rectangles of tiles, built in parallel on oneTBB workers (DESIGN.md §4).
#pragma once

#include "patchwork/build_tile.hpp"
#include "patchwork/tile.hpp"
#include "patchwork/tile_coord.hpp"
#include "patchwork/world_params.hpp"

#include <span>
#include <string>
#include <string_view>
#include <vector>

namespace patchwork {

/// The tiles [x0, x1] × [z0, z1], both ends inclusive.
struct TileRegion {
    int64_t x0 = 0, x1 = 0, z0 = 0, z1 = 0;

    bool operator==(const TileRegion&) const = default;

    /// At most 2^62 for a parsed region.
    uint64_t tile_count() const {
        return static_cast<uint64_t>(x1 - x0 + 1) * static_cast<uint64_t>(z1 - z0 + 1);
    }
    /// The coordinates row by row: z outer, x inner, ascending.
    std::vector<TileCoord> coords() const;
};

/// The largest |x| or |z| a region may name: half the level-0 limit, so that the tile of any
/// level containing a region's tile is a valid tile too (bake --levels).
inline constexpr int64_t kMaxTileCoord = max_tile_coord(0) / 2;

/// Why `region` is not a valid region (reversed, outside ±kMaxTileCoord, 2^31 tiles or more
/// along an axis), or an empty string when it is.
std::string region_problem(const TileRegion& region);

/// "X0:X1,Z0:Z1", as parse_region reads it.
std::string to_string(const TileRegion& region);

/// Parses "X0:X1,Z0:Z1" (inclusive, X0 <= X1, Z0 <= Z1, each within ±kMaxTileCoord, fewer than
/// 2^31 tiles along each axis). Throws patchwork::Error with the reason otherwise.
TileRegion parse_region(std::string_view text);

/// Builds `coords` with up to `threads` worker threads (0 = one per core) and returns the tiles
/// in the order of `coords`. Each tile is the same whatever the thread count or order.
std::vector<Tile> build_tiles(const WorldParams& params, std::span<const TileCoord> coords,
                              int threads, const TileBuildOptions& options = {});
/// The same for tiles of any level.
std::vector<Tile> build_tiles(const WorldParams& params, std::span<const TileKey> keys,
                              int threads, const TileBuildOptions& options = {});

} // namespace patchwork
