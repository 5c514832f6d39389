// Stage 3+5 in adaptive mode (SamplingMode::Adaptive, the default): the tile mesh by greedy
// insertion (greedy_mesher.hpp) from the stitched border, lifted to tile-local metres.
#pragma once

#include "tile/border.hpp"
#include "patchwork/build_context.hpp"
#include "tile/greedy_mesher.hpp"
#include "tile/height_grid.hpp"
#include "patchwork/tile_mesh.hpp"

namespace patchwork {

/// Meshes the tile with vertical error at most options.max_error metres (or stops at
/// options.max_triangles), no triangle crossing a constraint (field boundaries). Positions and
/// indices go to `out`; border chain first; `result` holds the mesher's own output in sample
/// coordinates. Returns whether the triangle budget stopped it before the error bound was met.
bool mesh_adaptive(BuildContext& ctx, const HeightGrid& grid, const BorderPoints& border,
                   std::span<const GridSegment> constraints, const GreedyMeshOptions& options,
                   GreedyMeshScratch& scratch, GreedyMeshResult& result, TileMesh& out);

} // namespace patchwork
