#include "patchwork/build_tile.hpp"

#include "tile/color_mapper.hpp"
#include "patchwork/error.hpp"
#include "tile/mesh_error.hpp"
#include "tile/scatter.hpp"
#include "tile/shade.hpp"
#include "tile/terrain_stages.hpp"
#include "tile/tile_scratch.hpp"
#include "tile/water.hpp"

namespace patchwork {

TileScratch::TileScratch() : buffers_(std::make_unique<Buffers>()) {}
TileScratch::~TileScratch() = default;
TileScratch::TileScratch(TileScratch&&) noexcept = default;
TileScratch& TileScratch::operator=(TileScratch&&) noexcept = default;

Tile build_tile(const Terrain& terrain, TileKey key, BuildContext& ctx, TileScratch& scratch, const TileBuildOptions& options) {
    if (key.level < 0 || key.level > kMaxLevel)
        throw Error("tile level " + std::to_string(key.level) + " is outside [0, " + std::to_string(kMaxLevel) + "]");
    // Global sample indices x·2^L·(N-1) (and one apron step) must stay inside int64.
    const int64_t limit = max_tile_coord(key.level);
    if (key.x < -limit || key.x > limit || key.z < -limit || key.z > limit)
        throw Error(describe(key) + " is outside the world: coordinates at this level are limited to ±" + std::to_string(limit));
    // The tile's own arrays are copied out of the scratch at their final sizes: one allocation
    // each, where building into the tile would regrow them from nothing every time.
    TileScratch::Buffers& b = scratch.buffers();
    TerrainStages& s = b.stages;
    const WorldParams& params = terrain.params();
    Tile tile;
    tile.key = key;
    tile.size_m = params.tile.size_m * static_cast<double>(key.span());

    const double max_error_m = terrain.mesh_max_error_m(key.level);
    const FieldMap fields(terrain);
    s.run(ctx, terrain, fields, key, options.check_triangulation);
    tile.terrain = s.mesh;
    tile.stats.budget_reached = s.budget_reached;
    if (s.budget_reached && ctx.log)
        ctx.log(describe(key) + ": sampling.max_triangles (" + std::to_string(params.sampling.max_triangles) +
                ") reached before the error bound");
    if (s.report.checked && !s.report.valid) throw Error(describe(key) + ": CGAL reports an invalid triangulation");

    shade(ctx, ColorMapper::for_world(params, terrain.height_range()), tile.terrain);
    if (params.color.mode == ColorMode::Terrain)
        tile.stats.fields = paint_fields(ctx, fields, s.grid, s.fields, s.fields_scratch, tile.terrain);
    build_water(ctx, params, s.grid, b.water_scratch, b.water);
    tile.water = b.water;
    // Objects are a few metres across: beyond level 0 they are smaller than a pixel or two
    // wherever the selection draws such a tile, so coarser levels leave them out (DESIGN.md §8).
    if (key.level == 0) scatter(ctx, terrain, fields, s.grid, s.fields, tile.terrain, s.fields_scratch, b.scatter, tile.objects);

    {
        ScopedStageTimer timer(ctx, Stage::Finish);
        tile.count_contents();
        TileStats& st = tile.stats;
        st.height_min_m = s.grid.min_m;
        st.height_max_m = s.grid.max_m;
        st.max_error_bound_m = params.sampling.mode == SamplingMode::Adaptive ? max_error_m : 0.0;
        if (options.measure_error) {
            const MeshError e = measure_mesh_error(s.grid, tile.terrain);
            st.max_error_m = e.max_m;
            st.rms_error_m = e.rms_m;
        }
    }
    tile.stats.stage_ms = ctx.stage_ms;
    return tile;
}

Tile build_tile(const Terrain& terrain, TileKey key, BuildContext& ctx, const TileBuildOptions& options) {
    // The calling thread's own (DESIGN.md §4: large buffers per worker thread), for callers that
    // keep none: a region's workers, the streamer's, the server's.
    thread_local TileScratch scratch;
    return build_tile(terrain, key, ctx, scratch, options);
}

Tile build_tile(const WorldParams& params, TileKey key, BuildContext& ctx, const TileBuildOptions& options) {
    const Terrain terrain(params);
    return build_tile(terrain, key, ctx, options);
}

} // namespace patchwork
