// export --format 3dtiles: a region's tiles of some levels as a static 3D Tiles 1.1 tileset.
#pragma once

#include "cli/option_values.hpp"

#include "tiles3d/implicit_tileset.hpp"

#include <filesystem>

namespace patchwork::cli {

/// What `patchwork export --format 3dtiles` was asked for (cmd_export.cpp parses it).
struct TilesetExport {
    TileRegion region;                 ///< level-0 tiles
    LevelRange levels;                 ///< the levels written
    int root_level = ImplicitTileset::kDefaultRootLevel;  ///< the root spans 2^root_level level-0 tiles
    std::filesystem::path dir;         ///< must be new or empty
    int threads = 0;                   ///< 0: one per core
    bool viewer = true;                ///< also write the web viewer (index.html)
    TilesetDelivery delivery;          ///< the tiles' compression, the georeference
    bool gzip = false;                 ///< also write tileset.json.gz and each subtree's .gz
};

/// Writes the tileset; returns the exit status.
int export_3dtiles(const TilesetExport& e, const WorldParams& params);

} // namespace patchwork::cli
