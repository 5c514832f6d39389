// TileScratch::Buffers: everything build_tile reuses from one tile to the next, stage by stage,
// in one place (DESIGN.md §1 and §4: a stage's scratch is passed in, never hidden).
#pragma once

#include "patchwork/build_tile.hpp"
#include "patchwork/tile_mesh.hpp"
#include "tile/scatter.hpp"
#include "tile/terrain_stages.hpp"
#include "tile/water.hpp"

namespace patchwork {

struct TileScratch::Buffers {
    TerrainStages stages;  ///< heights to mesh, their outputs and working buffers
    TileMesh water;        ///< the water stage's output, copied into the tile at its final size
    WaterScratch water_scratch;
    ScatterScratch scatter;
};

} // namespace patchwork
