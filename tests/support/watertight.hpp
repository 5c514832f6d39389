// Watertightness, exactly: of a union of tile meshes, and of a closed model. For tile meshes,
// every vertex is placed in a frame whose
// origin is a level-0 tile (integer tile offsets first, then the float local coordinates), so the
// doubles are exact at any distance from the world origin, and the surface's edges are counted by
// direction.
#pragma once

#include "patchwork/tile_coord.hpp"
#include "patchwork/tile_mesh.hpp"
#include "patchwork/world_params.hpp"

#include <cstdint>
#include <map>
#include <utility>

namespace patchwork::test {

struct Surface {
    using Point = std::pair<double, double>;  ///< (x, z) metres from the frame's origin
    std::map<Point, uint32_t> height_bits;    ///< each vertex's height, as float bits
    std::map<std::pair<Point, Point>, int> directed;  ///< each directed edge's use count
    int height_conflicts = 0;                 ///< vertices met twice with different heights
};

/// Adds tile `key`'s mesh `m` (positions relative to the tile's corner) to `s`, in the frame of
/// level-0 tile `origin`.
void add_mesh(Surface& s, const WorldParams& params, TileKey key, const TileMesh& m, TileCoord origin);

/// What keeps a surface whose outline is the square [0, extent]² (metres) of its frame from being
/// watertight: edges without a twin inside the square (cracks, T-junctions), edges used twice in
/// one direction (overlaps), edges on the outline that have a twin (a fold along it), and shared
/// vertices with different heights. All zero for a watertight surface.
struct Defects {
    int open_inside = 0, doubled = 0, folded_outline = 0, height_conflicts = 0;
};
Defects defects(const Surface& s, double extent);

/// A model's signed volume by the divergence theorem (cubic metres): positive when every face
/// points outward.
double signed_volume(const TileMesh& m);

/// Directed edges (by exact position) without their reverse: 0 for a closed, consistently
/// oriented mesh.
int open_edges(const TileMesh& m);

} // namespace patchwork::test
