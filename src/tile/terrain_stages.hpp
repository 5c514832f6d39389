// The first half of the tile pipeline, heights to mesh, as one object that build_tile, the
// tests and the benchmarks share, so the order of the stages is written once (DESIGN.md §1):
//
//   heights ─► fields ─► border ─► (points) ─► mesh
//
// Fields come before the border because every place a field boundary crosses a tile edge is
// a border vertex; points run in the paper sampler's mode only. Every stage's output stays in
// the object for inspection; the buffers are reused from one tile to the next.
#pragma once

#include "tile/border.hpp"
#include "patchwork/build_context.hpp"
#include "world/field_map.hpp"
#include "tile/fields.hpp"
#include "tile/greedy_mesher.hpp"
#include "tile/height_grid.hpp"
#include "tile/point_selection.hpp"
#include "patchwork/terrain.hpp"
#include "patchwork/tile_coord.hpp"
#include "patchwork/tile_mesh.hpp"
#include "tile/triangulate.hpp"

namespace patchwork {

struct TerrainStages {
    // Outputs, stage by stage.
    HeightGrid grid;
    TileFields fields;
    BorderPoints border;
    PointSet points;        ///< paper mode only
    TileMesh mesh;          ///< positions and indices (shading comes later)
    bool budget_reached = false;     ///< adaptive: max_triangles stopped it before the bound
    TriangulationReport report;      ///< with check_validity

    // Scratch, the stages' own working buffers (DESIGN.md §1: passed in, never hidden).
    TerrainScratch terrain_scratch;
    FieldsScratch fields_scratch;   ///< also the shade stage's (paint_fields) and scatter's Voronoi cells
    SamplingScratch sampling;
    BorderScratch border_scratch;
    GreedyMeshScratch mesher;
    GreedyMeshResult greedy;

    /// Runs the stages for tile `key` of the world `terrain` describes (`map` is its field map).
    /// check_validity runs CGAL's validity check into `report` (tests: slow).
    void run(BuildContext& ctx, const Terrain& terrain, const FieldMap& map, TileKey key, bool check_validity = false);
};

} // namespace patchwork
