// The tile pipeline's first half (heights to mesh) run for one tile and kept for inspection:
// for the generator's own tests.
#pragma once

#include "patchwork/terrain.hpp"
#include "tile/terrain_stages.hpp"
#include "world/field_map.hpp"

namespace patchwork::test {

/// The stages up to the mesh (TerrainStages, with CGAL's validity check).
using StagedTile = TerrainStages;

inline StagedTile run_stages(const WorldParams& params, TileKey key) {
    StagedTile t;
    BuildContext ctx;
    const Terrain terrain(params);
    const FieldMap fields(terrain);
    t.run(ctx, terrain, fields, key, true);
    return t;
}
inline StagedTile run_stages(const WorldParams& params, TileCoord coord) { return run_stages(params, TileKey::level0(coord)); }

} // namespace patchwork::test
