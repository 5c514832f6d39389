#include "lod/stitched_view.hpp"

#include "patchwork/error.hpp"
#include "lod/lod_world.hpp"

namespace patchwork::cli {

StitchedView build_stitched_view(const WorldParams& params, const Terrain& terrain, LodView view, size_t max_tiles,
                                 const std::string& what, int threads, const TileBuildOptions& options) {
    StitchedView v;
    view.max_tiles = max_tiles;
    try {
        v.cut = select_lod(view, lod_world(terrain));
    } catch (const Error& e) {
        throw Error(std::string(e.what()) + " (--pixel-error, --view-distance)");
    }
    if (v.cut.tiles.size() > max_tiles)
        throw Error("the view selects " + std::to_string(v.cut.tiles.size()) + " tiles; " + what + " at most " + std::to_string(max_tiles) +
                    " (raise --pixel-error or lower --view-distance)");
    // The whole cut, hidden tiles too: the visible ones are stitched against them.
    const std::vector<TileKey> keys = v.cut.keys();
    v.tiles = build_tiles(params, keys, threads, options);
    std::vector<const Tile*> ptrs;
    for (const Tile& t : v.tiles) ptrs.push_back(&t);
    v.drawn = stitch_terrain(params, ptrs, &v.report);
    return v;
}

} // namespace patchwork::cli
