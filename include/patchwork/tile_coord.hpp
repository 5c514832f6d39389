// Tile addressing (DESIGN.md §1).
//
// Tile (x, z) covers the world square [x*S, (x+1)*S) × [z*S, (z+1)*S) metres for tile size S.
// Y is up. Samples: a tile has N samples per edge (N = WorldParams::tile.samples), spaced
// S/(N-1) metres; tile (x, z) owns global sample indices [x*(N-1), x*(N-1) + N-1] along x, so
// neighbouring tiles share their edge samples. Global sample indices are int64: even tile
// 2^31 with N = 2049 stays far inside int64 (2^42).
#pragma once

#include <compare>
#include <cstdint>

namespace patchwork {

struct TileCoord {
    int64_t x = 0;
    int64_t z = 0;
    friend auto operator<=>(const TileCoord&, const TileCoord&) = default;
};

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
