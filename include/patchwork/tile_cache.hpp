// TileCache: one SQLite file, MBTiles-style (DESIGN.md §5).
//
//   metadata(name TEXT PRIMARY KEY, value TEXT)   format_version, generator_version,
//                                                 world (canonical TOML), world_hash, created
//   tiles(x INTEGER, z INTEGER, lod INTEGER, data BLOB, PRIMARY KEY (x, z, lod))
//   contents(x, z, lod, encoding TEXT, hash INTEGER, data BLOB, PRIMARY KEY (x, z, lod, encoding))
//   requests(x0, x1, z0, z1, level_min, level_max, shard_k, shard_n)   what each bake asked for
//
// Rows hold encode_tile() bytes. A content row holds what a server sends for a tile in one
// encoding ("meshopt4": tile_glb.hpp's encoding_name), derived from its tile row and kept so
// that serving from the cache reads bytes instead of decoding a tile and writing a GLB; its
// hash (hash_bytes of the data) is checked on every read. Format 1 caches (before contents)
// are read as caches without content rows, and a writer adds the table and makes them format 2. Writes are transactions (a batch commits whole or not at all),
// so a killed writer never leaves a half-written tile. A writer runs in WAL mode (readers go on
// while it writes) and turns the file back to a single rollback-journal file when it closes, so
// a cache at rest is one file and read-only opens create nothing beside it.
//
// Everything read from the file is checked, as hostile input: the metadata (the stored world must
// parse, validate and hash to the stored hash), key columns (integers, levels in range) and
// request rows; tile bytes are checked by decode_tile. One TileCache is one connection: use it
// from one thread at a time (the bake gives the writer thread its own; readers open their own).
#pragma once

#include "patchwork/bake_request.hpp"
#include "patchwork/hash.hpp"  // hash_hex, for callers printing world hashes
#include "patchwork/tile.hpp"
#include "patchwork/world_params.hpp"

#include <cstdint>
#include <memory>
#include <optional>
#include <string>
#include <utility>
#include <vector>

struct sqlite3;
struct sqlite3_stmt;

namespace patchwork {

/// A content row to store: a tile's bytes in one encoding.
struct StoredContent {
    TileKey key;
    std::string encoding;
    std::vector<uint8_t> data;
};

/// A content row read back: its encoding, its bytes and their hash (hash_bytes, checked).
struct ContentRow {
    std::string encoding;
    std::vector<uint8_t> data;
    uint64_t hash = 0;
};

/// A content row's key.
struct ContentRowKey {
    TileKey key;
    std::string encoding;
    friend auto operator<=>(const ContentRowKey&, const ContentRowKey&) = default;
};

class TileCache {
public:
    enum class Mode { ReadOnly, ReadWrite };

    /// Opens (ReadWrite: creating if missing) the cache at `path` for `params`. A cache made for
    /// other world parameters or by another generator version is refused with an Error naming
    /// both, unless force_new, which empties it and starts afresh. Unreadable files, non-caches,
    /// damaged metadata and unwritable targets throw Error naming the file. Nothing in the file
    /// changes before it is accepted.
    TileCache(const std::string& path, const WorldParams& params, Mode mode, bool force_new = false);
    /// Opens an existing cache whatever its world (for info, verify, merge); the world comes from
    /// its metadata, which must be valid.
    static TileCache open_existing(const std::string& path, Mode mode);
    /// Whether a ReadWrite open of `path` could write: the file (when it exists) and its
    /// directory (where SQLite makes its -wal and -shm files, and a new cache) are writable.
    /// Otherwise the reason ("Read-only file system", "Permission denied"). Checked with
    /// access(2), so a read-only mount stops root too.
    static std::optional<std::string> why_not_writable(const std::string& path);
    ~TileCache();
    TileCache(TileCache&&) noexcept;
    TileCache& operator=(TileCache&&) = delete;

    /// The stored bytes of a tile (any level: the `lod` column is its level), or nullopt. A row
    /// whose data is not a blob comes back empty (decode_tile then calls it corrupt).
    std::optional<std::vector<uint8_t>> get(TileKey key);
    /// Stores a batch in one transaction (replacing rows with the same key), or as part of the
    /// transaction begin() opened.
    void put(const std::vector<std::pair<TileKey, std::vector<uint8_t>>>& batch);
    /// Every content row of `key` (none for a cache without contents), in one query. A row whose
    /// data does not match its stored hash (or is not a blob) throws Error naming the tile and
    /// the encoding: it is never returned.
    std::vector<ContentRow> get_contents(TileKey key);
    /// Stores content rows in one transaction (replacing rows with the same key and encoding),
    /// or as part of the transaction begin() opened.
    void put_contents(const std::vector<StoredContent>& batch);
    /// Every content row's key, ascending; rows with a damaged key are described in `bad_rows`
    /// and skipped (or throw Error naming the file when bad_rows is null).
    std::vector<ContentRowKey> content_keys(std::vector<std::string>* bad_rows = nullptr);
    uint64_t content_count();
    /// Total bytes of content data.
    uint64_t content_bytes();

    /// Copies what has been committed from the write-ahead log into the database file now
    /// (SQLite's passive checkpoint: it waits for no reader). A writer calls it between batches
    /// so that the copy overlaps its other work instead of falling on the commit that fills the
    /// log, or on closing, at the end. Failing to checkpoint loses nothing: the log keeps it.
    void checkpoint();
    /// Every stored key, ascending by (level, x, z). A row whose key is not three integers with
    /// the level in [0, kMaxLevel] throws Error naming the file, unless `bad_rows` is given:
    /// then each is described there and skipped.
    std::vector<TileKey> keys(std::vector<std::string>* bad_rows = nullptr);
    uint64_t count();
    /// Total bytes of tile data.
    uint64_t data_bytes();

    /// Records what a bake asked for (once; repeats are ignored).
    void add_request(const BakeRequest& request);
    /// Every recorded request (none for caches written before requests were recorded). A damaged
    /// row throws Error naming the file.
    std::vector<BakeRequest> requests();

    /// One transaction around many put() and add_request() calls: all of them or none.
    void begin();
    void commit();
    void rollback();

    const std::string& path() const { return path_; }
    /// The world the cache was made for (from its metadata, validated).
    const WorldParams& world() const { return world_; }
    const std::string& world_toml() const { return world_toml_; }
    uint64_t world_hash() const { return world_hash_; }
    /// The generator version that made its tiles.
    uint32_t generator_version() const { return generator_version_; }
    std::string metadata(const std::string& name);

private:
    TileCache() = default;
    void open(const std::string& path, Mode mode);
    void exec(const char* sql);
    bool has_table(const char* name);
    void init_schema(const WorldParams& params);
    void add_contents_table();
    void read_metadata();
    void close();

    sqlite3* db_ = nullptr;
    // The statements every read prepares again otherwise (a server reads thousands a second),
    // prepared on first use and finalised on close.
    sqlite3_stmt* get_tile_ = nullptr;
    sqlite3_stmt* get_contents_ = nullptr;
    std::string path_;
    WorldParams world_;
    std::string world_toml_;
    uint64_t world_hash_ = 0;
    uint32_t generator_version_ = 0;
    bool writer_ = false;          ///< switched to WAL: back to a single file on close
    bool has_contents_ = false;    ///< the contents table exists (format 2)
    bool in_transaction_ = false;  ///< begin() was called
};

} // namespace patchwork
