// The water stage: the paper's separate water plane, per tile.
//
// The tile is divided into water.cells_per_tile² cells on sample boundaries; a cell whose
// lowest sample lies below the water level gets a flat quad at the water level. Cell corners
// on the tile edge are the same in both neighbours, so the water of neighbouring tiles meets.
// Quads are coloured in shades of blue by the depth under them (shallow turquoise, deep navy).
#pragma once

#include "patchwork/build_context.hpp"
#include "tile/height_grid.hpp"
#include "patchwork/tile_mesh.hpp"
#include "patchwork/world_params.hpp"

#include <vector>

namespace patchwork {

/// The water stage's buffer, reused from one tile to the next.
struct WaterScratch {
    std::vector<int> cell_edges;  ///< the cells' boundaries, in the grid's samples
};

/// Writes the tile's water surface to `out` (empty when the tile is dry).
void build_water(BuildContext& ctx, const WorldParams& params, const HeightGrid& grid, WaterScratch& scratch, TileMesh& out);

} // namespace patchwork
