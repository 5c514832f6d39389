// A camera's level-of-detail cut, built and stitched as the viewer draws it: what `export
// --view` writes and what `render` shows without --region.
#pragma once

#include "lod/lod_selection.hpp"
#include "lod/lod_stitch.hpp"
#include "patchwork/region.hpp"
#include "patchwork/terrain.hpp"

#include <string>
#include <vector>

namespace patchwork::cli {

struct StitchedView {
    LodCut cut;                  ///< the selection, priority order
    std::vector<Tile> tiles;     ///< tiles[k] is cut.tiles[k]
    std::vector<TileMesh> drawn; ///< their terrain as drawn (stitched)
    StitchReport report;
};

/// Selects the cut for `view` (at most `max_tiles`; more is an Error naming --pixel-error and
/// --view-distance, with `what` saying who refuses, e.g. "export writes"), builds its tiles
/// with `threads` workers (0: one per core) and stitches them.
StitchedView build_stitched_view(const WorldParams& params, const Terrain& terrain, LodView view, size_t max_tiles,
                                 const std::string& what, int threads, const TileBuildOptions& options = {});

} // namespace patchwork::cli
