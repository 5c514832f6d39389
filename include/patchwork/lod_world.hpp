// The LodWorld of a world: what the selection (lod_selection.hpp) needs to know about its tiles,
// from the terrain: tile size, each level's mesh error bound and the world's height bounds.
#pragma once

#include "patchwork/lod_selection.hpp"
#include "patchwork/terrain.hpp"

namespace patchwork {

inline LodWorld lod_world(const Terrain& terrain) {
    LodWorld w;
    w.tile_size_m = terrain.params().tile.size_m;
    for (int level = 0; level <= kMaxLevel; ++level) w.geometric_error_m[static_cast<size_t>(level)] = terrain.mesh_max_error_m(level);
    const HeightRange r = terrain.height_range();
    w.height_min_m = r.min_m;
    w.height_max_m = r.max_m;
    return w;
}

} // namespace patchwork
