// What a static 3D Tiles export consists of, as a pure function of the world, the root level,
// the region, the levels and the delivery: the subtree files, the content tiles (in a fixed
// order: the coarsest level first, then rows of z, then x), the files every shard writes alike
// (tileset.json, its .gz, the web viewer), and which shard of N owns each. `export` writes a
// plan and `export --verify` checks a directory against one, so both see the same files.
//
// Ownership: tile (level, x, z) belongs to shard shard_of(key, N) — the slice a `bake
// --shard K/N` makes, so a shard's cache feeds the same shard's export — and the i-th subtree
// file (ascending) to shard i mod N. Each file has exactly one owner; the shared files are
// written by every shard with the same bytes.
#pragma once

#include "app/export_record.hpp"
#include "cli/option_values.hpp"

#include "tiles3d/implicit_tileset.hpp"
#include "patchwork/terrain.hpp"
#include "patchwork/world_params.hpp"

#include <cstdint>
#include <filesystem>
#include <memory>
#include <string>
#include <vector>

namespace patchwork::cli {

/// What `export --format 3dtiles` writes (besides where and how).
struct ExportScope {
    TileRegion region;  ///< level-0 tiles
    LevelRange levels;
    int root_level = ImplicitTileset::kDefaultRootLevel;
    TilesetDelivery delivery;
    bool gzip = false;    ///< .gz siblings of tileset.json and the subtrees
    bool viewer = true;   ///< the web viewer's files (from PATCHWORK_WEB_DIR)
};

class ExportPlan {
public:
    /// Throws patchwork::Error naming the problem when the region leaves the root or the
    /// levels do not fit under it, or the web viewer cannot be read.
    ExportPlan(const WorldParams& params, const ExportScope& scope);

    const WorldParams& params() const { return params_; }
    const Terrain& terrain() const { return *terrain_; }
    const ImplicitTileset& tileset() const { return *tileset_; }
    const ExportScope& scope() const { return scope_; }

    /// Content tiles, all shards.
    uint64_t tile_count() const { return tile_count_; }
    /// The path of tile `key`'s content, relative to the directory.
    std::string tile_path(TileKey key) const;
    static bool owns_tile(TileKey key, Shard shard) { return tile_owner(key, shard.n) == shard.k; }
    /// The shard of N that writes tile `key` (bake's slice: shard_of).
    static uint32_t tile_owner(TileKey key, uint32_t n);

    /// Subtree roots, ascending; the i-th belongs to shard i mod N.
    const std::vector<ImplicitTile>& subtree_roots() const { return subtree_roots_; }
    static bool owns_subtree(size_t index, Shard shard) { return subtree_owner(index, shard.n) == shard.k; }
    static uint32_t subtree_owner(size_t index, uint32_t n) { return n <= 1 ? 0 : static_cast<uint32_t>(index % n); }

    /// A file every shard writes: tileset.json, tileset.json.gz, the web viewer's.
    struct SharedFile {
        std::string path;
        std::vector<uint8_t> bytes;
    };
    const std::vector<SharedFile>& shared_files() const { return shared_; }

    /// The record of this plan (export_record.hpp).
    ExportRecord record() const;

    /// Walks the content tiles in the plan's order.
    class TileCursor {
    public:
        explicit TileCursor(const ExportPlan& plan);
        /// The next tile, or false after the last.
        bool next(TileKey& key);

    private:
        const ExportPlan& plan_;
        int level_;
        TileRegion rect_;
        int64_t x_, z_;
    };

private:
    WorldParams params_;
    ExportScope scope_;
    std::unique_ptr<Terrain> terrain_;
    std::unique_ptr<ImplicitTileset> tileset_;
    uint64_t tile_count_ = 0;
    std::vector<ImplicitTile> subtree_roots_;
    std::vector<SharedFile> shared_;
};

} // namespace patchwork::cli
