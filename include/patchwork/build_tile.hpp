// build_tile: the one driver of the tile pipeline (DESIGN.md §1):
//
//   [heights ─► fields ─► border ─► (points) ─► mesh] ─► shade ─► water ─► scatter ─► finish
//
// The bracketed half is TerrainStages::run (terrain_stages.hpp), which the tests and the
// benchmarks run too; the rest is written here only.
//
// It is single-threaded and re-entrant: call it from any number of threads at once, each with
// its own TileScratch (or none: then the calling thread's own is used).
#pragma once

#include "patchwork/build_context.hpp"
#include "patchwork/terrain.hpp"
#include "patchwork/tile.hpp"
#include "patchwork/world_params.hpp"

#include <memory>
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

/// The buffers one tile's build reuses for the next — every stage's outputs and working arrays,
/// a few megabytes once warm — so that a warm build allocates almost nothing (on the development
/// VM fresh memory costs about as much as the triangulation). What a scratch held never changes
/// a tile: a tile is the same whatever was built with the scratch before. One per thread at a
/// time; move-only; the contents are the library's own.
class TileScratch {
public:
    TileScratch();
    ~TileScratch();
    TileScratch(TileScratch&&) noexcept;
    TileScratch& operator=(TileScratch&&) noexcept;

    struct Buffers;  ///< tile/tile_scratch.hpp (internal)
    Buffers& buffers() { return *buffers_; }

private:
    std::unique_ptr<Buffers> buffers_;
};

/// Builds tile `key` of the world `terrain` describes, with `scratch`'s buffers. A level above
/// kMaxLevel (or negative), or a tile beyond max_tile_coord(level), throws patchwork::Error.
/// Objects are placed on level 0 only.
Tile build_tile(const Terrain& terrain, TileKey key, BuildContext& ctx, TileScratch& scratch,
                const TileBuildOptions& options = {});

/// The same with the calling thread's own TileScratch, kept from one call to the next.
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
