// TileCache: one SQLite file (WAL mode), MBTiles-style (DESIGN.md §5).
//
//   metadata(name TEXT PRIMARY KEY, value TEXT)   format_version, generator_version,
//                                                 world (canonical TOML), world_hash, created
//   tiles(x INTEGER, z INTEGER, lod INTEGER, data BLOB, PRIMARY KEY (x, z, lod))
//
// Rows hold encode_tile() bytes. Writes are transactions (a batch commits whole or not at all),
// so a killed writer never leaves a half-written tile. One TileCache is one connection: use it
// from one thread at a time (the bake gives the writer thread its own; readers open their own).
#pragma once

#include "patchwork/tile.hpp"
#include "patchwork/world_params.hpp"

#include <cstdint>
#include <memory>
#include <optional>
#include <string>
#include <utility>
#include <vector>

struct sqlite3;

namespace patchwork {

class TileCache {
public:
    enum class Mode { ReadOnly, ReadWrite };

    /// Opens (ReadWrite: creating if missing) the cache at `path` for `params`. A cache made for
    /// other world parameters is refused with an Error naming both hashes, unless force_new, which
    /// empties it and starts afresh. Unreadable files, non-caches and unwritable targets throw
    /// Error naming the file.
    TileCache(const std::string& path, const WorldParams& params, Mode mode, bool force_new = false);
    /// Opens an existing cache whatever its world (for info, verify, merge); the world comes from
    /// its metadata.
    static TileCache open_existing(const std::string& path, Mode mode);
    ~TileCache();
    TileCache(TileCache&&) noexcept;
    TileCache& operator=(TileCache&&) = delete;

    /// The stored bytes of a tile (any level: the `lod` column is its level), or nullopt.
    std::optional<std::vector<uint8_t>> get(TileKey key);
    /// Stores a batch in one transaction (replacing rows with the same key).
    void put(const std::vector<std::pair<TileKey, std::vector<uint8_t>>>& batch);
    /// Every stored key, ascending by (level, x, z).
    std::vector<TileKey> keys();
    uint64_t count();
    /// Total bytes of tile data.
    uint64_t data_bytes();

    const std::string& path() const { return path_; }
    /// The world the cache was made for (from its metadata).
    const std::string& world_toml() const { return world_toml_; }
    uint64_t world_hash() const { return world_hash_; }
    std::string metadata(const std::string& name);

private:
    TileCache() = default;
    void exec(const char* sql);
    void init_schema(const WorldParams& params);
    void read_metadata();

    sqlite3* db_ = nullptr;
    std::string path_;
    std::string world_toml_;
    uint64_t world_hash_ = 0;
};

/// The world hash as 16 hex digits (as cache messages and `cache info` print it).
std::string hash_hex(uint64_t hash);

} // namespace patchwork
