// Stage 7, scatter: hedgerow trees, scattered trees and sheep, placed by global rules of world
// position so that every object is generated the same by every tile that looks at it, and
// kept only by the tile that owns its anchor (DESIGN.md §2: objects belong to one tile).
//
//  * Hedgerow trees stand along each field boundary that touches farmland (an edge of the
//    Voronoi diagram, computed in the frame of its smaller field's grid cell), every
//    objects.hedgerow_spacing_m with jitter; a run of six is left out now and then as a gate.
//  * Scattered trees: one candidate per objects.tree_cell_m cell of a global grid, kept with a
//    probability from a forest-mask fBm (copses and forests), fewer on mountains, none in
//    water, on farmland or on cliffs. Conifers on the heights, round trees below.
//  * Sheep: a loose flock around the seed of each pasture, only inside that pasture at least
//    objects.sheep_clearance_m from its boundary (so clear of the hedgerows), on dry and gentle
//    ground, at least objects.sheep_spacing_m apart; each stands along the surface normal.
//  * Clouds: objects.clouds_per_tile on average, floating around objects.cloud_height_m above
//    the water, each with its own shape (a variant seed for make_cloud).
#pragma once

#include "patchwork/build_context.hpp"
#include "world/field_map.hpp"
#include "tile/fields.hpp"
#include "tile/height_grid.hpp"
#include "patchwork/instances.hpp"
#include "patchwork/terrain.hpp"
#include "patchwork/tile_mesh.hpp"

#include <vector>

namespace patchwork {

/// One cloud, as the world's rule places it: position in metres from its level-0 tile's
/// origin (y above the water), yaw (radians), scale, shape in [0, kCloudShapes).
struct CloudAnchor {
    glm::vec3 position;
    float yaw, scale;
    uint32_t variant;
};

/// The scatter stage's buffers, reused from one tile to the next by whoever owns the pipeline's
/// scratch (DESIGN.md §4).
struct ScatterScratch {
    std::vector<uint32_t> bucket_start;      ///< the surface's buckets: b's triangles are [start[b], start[b + 1])
    std::vector<uint32_t> bucket_triangles;
    std::vector<VoronoiEdge> edges;          ///< one field's Voronoi cell
    std::vector<std::pair<double, double>> flock;  ///< one pasture's sheep so far (samples from its seed)
    std::vector<CloudAnchor> clouds;
    std::vector<Instance> placed;            ///< in placement order, before the sort by kind
    /// The forest mask, made again only when the world or the sample spacing changes.
    Fbm forest;
    uint64_t forest_seed = 0;
    double forest_wavelength = -1.0;  ///< samples; -1: none made yet
};

/// The clouds owned by level-0 tile `c` (0 to 2). They do not depend on the terrain, so anyone
/// can enumerate them without building the tile: the viewer draws them to the horizon this way.
/// scatter() places exactly these.
void tile_clouds(const WorldParams& params, TileCoord c, std::vector<CloudAnchor>& out);

/// Places the tile's objects into `out` (sorted by kind, then placement order). Where they go
/// is decided by the terrain; they stand on `surface` (the tile's terrain mesh, as drawn), and
/// sheep take its face normal as their up axis.
void scatter(BuildContext& ctx, const Terrain& terrain, const FieldMap& map, const HeightGrid& grid,
             TileFields& fields, const TileMesh& surface, FieldsScratch& cells, ScatterScratch& scratch, Instances& out);

} // namespace patchwork
