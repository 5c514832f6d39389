// The LodWorld of a world: what the selection (lod_selection.hpp) needs to know about its tiles,
// from the terrain: tile size, each level's mesh error bound and the world's height bounds.
//
// What the error means. A level-L mesh is within mesh_max_error_m(L) of the level's own
// surface h_L, which is band-limited: detail finer than two of the level's sample spacings
// (the octaves Fbm::octaves_for_step drops) is filtered out on purpose, as a mipmap filters a
// texture, rather than aliased into the coarse mesh. The selection bounds the screen-space
// error of that surface; the filtered detail is under about four pixels across wherever the
// default bound places a level. Worst-case bounds on the filtered detail (the mountains'
// slope times the dropped amplitude) would be several times the mesh bound and push coarse
// levels beyond the view distance for the rare peak that reaches them.
// In paper mode (no bound) and with sampling.max_error = 0 (an exact mesh, whose error says
// nothing about the next level) the default fraction 0.0008 of the height range stands in.
#pragma once

#include "lod/lod_selection.hpp"
#include "patchwork/terrain.hpp"

namespace patchwork {

inline LodWorld lod_world(const Terrain& terrain) {
    LodWorld w;
    w.tile_size_m = terrain.params().tile.size_m;
    const WorldParams& p = terrain.params();
    const HeightRange r = terrain.height_range();
    const bool bounded = p.sampling.mode == SamplingMode::Adaptive && p.sampling.max_error > 0.0;
    double stand_in = WorldParams{}.sampling.max_error * (r.max_m - r.min_m);
    for (int level = 0; level <= kMaxLevel; ++level) {
        w.geometric_error_m[static_cast<size_t>(level)] = bounded ? terrain.mesh_max_error_m(level) : stand_in;
        stand_in *= p.lod.error_growth;
    }
    w.height_min_m = r.min_m;
    w.height_max_m = r.max_m;
    return w;
}

} // namespace patchwork
