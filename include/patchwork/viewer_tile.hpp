// What the viewer streams per tile: the tile, plus the meshes of its clouds (built on the
// worker thread with the tile, so no frame pays for OpenVDB).
#pragma once

#include "patchwork/tile.hpp"

#include <vector>

namespace patchwork {

struct ViewerTile {
    Tile tile;
    std::vector<TileMesh> clouds;  ///< one per Cloud instance, in the order of tile.objects
};

} // namespace patchwork
