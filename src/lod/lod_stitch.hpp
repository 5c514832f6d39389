// Crack-free joins between levels of detail, applied when a selection is drawn or exported
// (DESIGN.md §8). Tiles stay pure: this reads what travels inside them and returns the
// terrain meshes as they are to be drawn.
//
// Where a tile T of level L is drawn beside a tile C of level L+1, the shared stretch of edge
// must be one polyline on both sides:
//  * T's side follows C's polyline: every border vertex of T that a level-(L+1) tile touches
//    takes its coarse height (TileMesh::border_coarse_heights), i.e. its height on C's edge.
//    Border nesting (border.hpp) guarantees that each of C's vertices on the stretch is one of
//    T's, with bit-identical height there, so T's side now lies exactly on C's polyline.
//  * C gains T's extra vertices: each of C's border triangles along the stretch is split into
//    a fan at the vertices T has between the triangle's two border corners, with T's coarse
//    heights (the same floats). No T-junctions: every edge of the union is shared by exactly
//    two triangles.
// A vertex touched by a tile two or more levels coarser cannot be joined; such contacts are
// counted (a balanced selection, lod_selection.hpp, has none).
//
// Cost: a copy of each target mesh, and a few ordered-map look-ups per border vertex (about
// 12 ms for a whole 88-tile cut of the default world on the development machine).
#pragma once

#include "patchwork/tile.hpp"
#include "patchwork/world_params.hpp"

#include <span>
#include <vector>

namespace patchwork {

struct StitchReport {
    uint64_t vertices_lowered = 0;  ///< border vertices moved onto a coarser neighbour's polyline
    uint64_t vertices_inserted = 0; ///< vertices added to coarser tiles' borders
    uint64_t unbalanced = 0;        ///< border vertices touched by a tile 2+ levels coarser (cracks)
};

/// The terrain of each tile in `tiles` as drawn beside the others: out[k] for tiles[k].
/// `tiles` must not overlap (a selection's drawn set); tiles of any level, any order. Tiles
/// are not modified. With `targets` (one flag per tile), only the flagged tiles' meshes are
/// made (the others stay empty and only serve as neighbours): a tile's stitched mesh depends
/// only on itself and the tiles that touch it, so passing those alone gives the same result.
std::vector<TileMesh> stitch_terrain(const WorldParams& params, std::span<const Tile* const> tiles,
                                     StitchReport* report = nullptr, std::span<const uint8_t> targets = {});

} // namespace patchwork
