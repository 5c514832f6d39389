// build_tile: the one driver of the tile pipeline (DESIGN.md §1):
//
//   [heights ─► fields ─► border ─► (points) ─► mesh] ─► shade ─► water ─► scatter ─► finish
//
// The bracketed half is TerrainStages::run (terrain_stages.hpp), which the tests and the
// benchmarks run too; the rest is written here only.
//
// It is single-threaded and re-entrant: call it from any number of threads at once. Each
// thread keeps its own scratch buffers between calls (fresh memory is slow on this VM).
#pragma once

#include "patchwork/build_context.hpp"
#include "patchwork/terrain.hpp"
#include "patchwork/tile.hpp"
#include "patchwork/world_params.hpp"

#include <string>

namespace patchwork {

struct TileBuildOptions {
    /// Measure the mesh's vertical error over every sample into stats.max_error_m and
    /// stats.rms_error_m (0 otherwise): an independent check that costs about 15% of a build,
    /// so only a caller that reports the figures asks for it (`patchwork tile`, the tests).
    bool measure_error = false;
    /// Run CGAL's triangulation validity check; a failure throws (tests only: slow).
    bool check_triangulation = false;
};

/// Builds tile `key` of the world `terrain` describes. A level above kMaxLevel (or negative)
/// throws patchwork::Error. Objects are placed on level 0 only.
Tile build_tile(const Terrain& terrain, TileKey key, BuildContext& ctx,
                const TileBuildOptions& options = {});

/// Convenience: builds the Terrain (microseconds) and then the tile. params must be valid.
Tile build_tile(const WorldParams& params, TileKey key, BuildContext& ctx,
                const TileBuildOptions& options = {});

/// Level-0 tile `coord`.
inline Tile build_tile(const Terrain& terrain, TileCoord coord, BuildContext& ctx, const TileBuildOptions& options = {}) {
    return build_tile(terrain, TileKey::level0(coord), ctx, options);
}
inline Tile build_tile(const WorldParams& params, TileCoord coord, BuildContext& ctx, const TileBuildOptions& options = {}) {
    return build_tile(params, TileKey::level0(coord), ctx, options);
}

} // namespace patchwork
