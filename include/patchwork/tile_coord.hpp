// Tile addressing (DESIGN.md §1, §8).
//
// Level-0 tile (x, z) covers the world square [x*S, (x+1)*S) × [z*S, (z+1)*S) metres for tile
// size S. Y is up. Samples: a tile has N samples per edge (N = WorldParams::tile.samples),
// spaced S/(N-1) metres; tile (x, z) owns global sample indices [x*(N-1), x*(N-1) + N-1] along
// x, so neighbouring tiles share their edge samples. Global sample indices are int64: even
// tile 2^31 with N = 2049 stays far inside int64 (2^42).
//
// Level-L tile TileKey{L, x, z} covers the 2^L × 2^L level-0 tiles [x·2^L, (x+1)·2^L) along
// each axis: the square [x·S·2^L, (x+1)·S·2^L). It has the same N samples per edge, spaced
// 2^L times wider, at the level-0 global sample indices x·2^L·(N-1) + k·2^L.
#pragma once

#include <compare>
#include <cstdint>
#include <limits>
#include <string>

namespace patchwork {

/// The coarsest level of detail: a level-12 tile spans 4096 level-0 tiles (about 1000 km
/// across with the default 256 m tiles).
inline constexpr int kMaxLevel = 12;

struct TileCoord {
    int64_t x = 0;
    int64_t z = 0;
    friend auto operator<=>(const TileCoord&, const TileCoord&) = default;
};

/// Names a tile of any level: level in [0, kMaxLevel], x and z in that level's tile units.
/// Ordered by level, then x, then z. Always spelled with all three numbers (no aggregate
/// initialisation), so a level-0 coordinate pair {x, z} can never pass for {level, x}.
struct TileKey {
    int level = 0;
    int64_t x = 0;
    int64_t z = 0;
    constexpr TileKey() = default;
    constexpr TileKey(int level_, int64_t x_, int64_t z_) : level(level_), x(x_), z(z_) {}
    friend auto operator<=>(const TileKey&, const TileKey&) = default;

    static TileKey level0(TileCoord c) { return {0, c.x, c.z}; }
    /// The tile's position in its own level's units.
    TileCoord coord() const { return {x, z}; }
    /// Level-0 tiles along one edge: 2^level.
    int64_t span() const { return int64_t{1} << level; }
    /// The level-0 tile at the tile's lower corner (x·2^L, z·2^L).
    TileCoord first_level0() const { return {x * span(), z * span()}; }
    /// The tile one level up that contains this one (level < kMaxLevel).
    TileKey parent() const { return {level + 1, floor_shift(x, 1), floor_shift(z, 1)}; }
    /// Child k in [0, 4) one level down (level > 0): k&1 along x, k>>1 along z.
    TileKey child(int k) const { return {level - 1, 2 * x + (k & 1), 2 * z + (k >> 1)}; }
    /// The level-`to` tile (to >= level) that contains this one.
    TileKey ancestor(int to) const { return {to, floor_shift(x, to - level), floor_shift(z, to - level)}; }

    /// floor(v / 2^s) for any sign of v (an arithmetic shift).
    static int64_t floor_shift(int64_t v, int s) { return v >> s; }
};

/// "tile L<level> (<x>, <z>)", for messages.
inline std::string describe(TileKey key) {
    return "tile L" + std::to_string(key.level) + " (" + std::to_string(key.x) + ", " + std::to_string(key.z) + ")";
}

/// The largest |x| or |z| of a level-`level` tile: its global sample indices (x·2^level
/// times up to 4096 samples per edge, plus an apron sample) stay inside int64.
inline constexpr int64_t max_tile_coord(int level) { return ((INT64_MAX / 4096) >> level) - 1; }

/// A position in the world as an integer global sample index plus a fraction of a sample in
/// [0, 1) along each axis. This keeps full precision at any distance from the origin
/// (DESIGN.md §2, precision far from the origin).
struct SamplePos {
    int64_t ix = 0;
    int64_t iz = 0;
    double fx = 0.0;  ///< [0, 1)
    double fz = 0.0;  ///< [0, 1)
};

} // namespace patchwork
