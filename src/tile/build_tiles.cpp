// build_tiles (region.hpp): many tiles at once on oneTBB workers. Apart from region.cpp's
// parsing, so code that only names regions (the router, its fuzz target) needs no tile builder.
#include "patchwork/region.hpp"

#include <tbb/parallel_for.h>
#include <tbb/task_arena.h>

namespace patchwork {

std::vector<Tile> build_tiles(const WorldParams& params, std::span<const TileKey> keys, int threads,
                              const TileBuildOptions& options) {
    const Terrain terrain(params);
    std::vector<Tile> tiles(keys.size());
    tbb::task_arena arena(threads > 0 ? threads : tbb::task_arena::automatic);
    arena.execute([&] {
        tbb::parallel_for(tbb::blocked_range<size_t>(0, keys.size(), 1), [&](const tbb::blocked_range<size_t>& r) {
            for (size_t k = r.begin(); k != r.end(); ++k) {
                BuildContext ctx;
                tiles[k] = build_tile(terrain, keys[k], ctx, options);
            }
        });
    });
    return tiles;
}

std::vector<Tile> build_tiles(const WorldParams& params, std::span<const TileCoord> coords, int threads,
                              const TileBuildOptions& options) {
    std::vector<TileKey> keys;
    keys.reserve(coords.size());
    for (TileCoord c : coords) keys.push_back(TileKey::level0(c));
    return build_tiles(params, keys, threads, options);
}

} // namespace patchwork
