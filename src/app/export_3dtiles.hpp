// export --format 3dtiles: a region's tiles of some levels as a static 3D Tiles 1.1 tileset,
// in any size, in shards, resumably; and export --verify, which checks such a directory.
#pragma once

#include "app/export_plan.hpp"
#include "cli/option_values.hpp"

#include <filesystem>
#include <optional>
#include <string>

namespace patchwork::cli {

/// What `patchwork export --format 3dtiles` was asked for (cmd_export.cpp parses it).
struct TilesetExport {
    ExportScope scope;
    std::filesystem::path dir;  ///< new, empty, or holding this same export (continued)
    Shard shard;                ///< the slice this run writes
    std::string from_cache;     ///< a baked cache to take tiles from where it has them; empty: none
    int threads = 0;            ///< 0: one per core
    bool quiet = false;         ///< no progress display
};

/// Writes the shard's files that are not there yet; returns the exit status.
int export_3dtiles(const TilesetExport& e, const WorldParams& params);

/// What `patchwork export --verify DIR` was asked for.
struct TilesetVerify {
    std::filesystem::path dir;
    uint64_t regenerate = 0;  ///< tiles to rebuild and compare, spread over the export; UINT64_MAX: all
    int threads = 0;
};

/// Checks the directory against its record and manifests (export_record.hpp,
/// export_manifest.hpp): prints what is good, missing, wrong or stray; returns 0 when all is
/// well, 1 otherwise. Throws patchwork::Error when the directory holds no readable export.
int verify_3dtiles(const TilesetVerify& v);

} // namespace patchwork::cli
