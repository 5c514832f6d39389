#include "patchwork/tile_cache.hpp"

#include "patchwork/error.hpp"

#include <sqlite3.h>

#include <chrono>
#include <cstdio>

namespace patchwork {

namespace {

constexpr int kCacheFormatVersion = 1;

// A prepared statement, finalised with its owner.
class Statement {
public:
    Statement(sqlite3* db, const char* sql) : db_(db) {
        if (sqlite3_prepare_v2(db, sql, -1, &st_, nullptr) != SQLITE_OK)
            throw Error(std::string("SQLite cannot prepare a statement: ") + sqlite3_errmsg(db));
    }
    ~Statement() { sqlite3_finalize(st_); }
    Statement(const Statement&) = delete;
    Statement& operator=(const Statement&) = delete;
    sqlite3_stmt* get() { return st_; }
    bool step() {
        const int rc = sqlite3_step(st_);
        if (rc == SQLITE_ROW) return true;
        if (rc == SQLITE_DONE) return false;
        throw Error(std::string("SQLite: ") + sqlite3_errmsg(db_));
    }

private:
    sqlite3* db_;
    sqlite3_stmt* st_ = nullptr;
};

} // namespace

std::string hash_hex(uint64_t h) {
    char buf[17];
    std::snprintf(buf, sizeof buf, "%016llx", static_cast<unsigned long long>(h));
    return buf;
}

void TileCache::exec(const char* sql) {
    char* err = nullptr;
    if (sqlite3_exec(db_, sql, nullptr, nullptr, &err) != SQLITE_OK) {
        const std::string msg = err ? err : sqlite3_errmsg(db_);
        sqlite3_free(err);
        throw Error("cache '" + path_ + "': " + msg);
    }
}

TileCache::TileCache(const std::string& path, const WorldParams& params, Mode mode, bool force_new) : path_(path) {
    const int flags = mode == Mode::ReadOnly ? SQLITE_OPEN_READONLY : (SQLITE_OPEN_READWRITE | SQLITE_OPEN_CREATE);
    if (sqlite3_open_v2(path.c_str(), &db_, flags | SQLITE_OPEN_NOMUTEX, nullptr) != SQLITE_OK) {
        const std::string msg = db_ ? sqlite3_errmsg(db_) : "out of memory";
        sqlite3_close(db_);
        db_ = nullptr;
        throw Error("cannot open cache '" + path + "': " + msg);
    }
    sqlite3_busy_timeout(db_, 10000);
    try {
        if (mode == Mode::ReadWrite) {
            exec("PRAGMA journal_mode=WAL");
            exec("PRAGMA synchronous=NORMAL");
        }
        Statement has(db_, "SELECT count(*) FROM sqlite_master WHERE type='table' AND name='metadata'");
        has.step();
        const bool exists = sqlite3_column_int(has.get(), 0) > 0;
        if (!exists) {
            if (mode == Mode::ReadOnly) throw Error("'" + path + "' is not a Patchwork tile cache");
            init_schema(params);
        }
        read_metadata();
        const uint64_t want = params_hash(params);
        if (world_hash_ != want) {
            if (!force_new || mode == Mode::ReadOnly)
                throw Error("cache '" + path + "' was made for world " + hash_hex(world_hash_) + ", not this world " + hash_hex(want) +
                            " (use --force-new to start a fresh cache there)");
            exec("BEGIN IMMEDIATE");
            exec("DELETE FROM tiles");
            exec("DELETE FROM metadata");
            exec("COMMIT");
            init_schema(params);
            read_metadata();
        }
    } catch (...) {
        sqlite3_close(db_);
        db_ = nullptr;
        throw;
    }
}

TileCache TileCache::open_existing(const std::string& path, Mode mode) {
    TileCache c;
    c.path_ = path;
    const int flags = mode == Mode::ReadOnly ? SQLITE_OPEN_READONLY : SQLITE_OPEN_READWRITE;
    if (sqlite3_open_v2(path.c_str(), &c.db_, flags | SQLITE_OPEN_NOMUTEX, nullptr) != SQLITE_OK)
        throw Error("cannot open cache '" + path + "': " + (c.db_ ? sqlite3_errmsg(c.db_) : "out of memory"));
    sqlite3_busy_timeout(c.db_, 10000);
    Statement has(c.db_, "SELECT count(*) FROM sqlite_master WHERE type='table' AND name='metadata'");
    try {
        has.step();
    } catch (const Error&) {
        throw Error("'" + path + "' is not a Patchwork tile cache (not an SQLite database)");
    }
    if (sqlite3_column_int(has.get(), 0) == 0) throw Error("'" + path + "' is not a Patchwork tile cache");
    c.read_metadata();
    return c;
}

TileCache::~TileCache() {
    if (db_) sqlite3_close(db_);
}

TileCache::TileCache(TileCache&& o) noexcept
    : db_(std::exchange(o.db_, nullptr)), path_(std::move(o.path_)), world_toml_(std::move(o.world_toml_)), world_hash_(o.world_hash_) {}

void TileCache::init_schema(const WorldParams& params) {
    exec("BEGIN IMMEDIATE");
    exec("CREATE TABLE IF NOT EXISTS metadata (name TEXT PRIMARY KEY, value TEXT NOT NULL)");
    exec("CREATE TABLE IF NOT EXISTS tiles (x INTEGER NOT NULL, z INTEGER NOT NULL, lod INTEGER NOT NULL, data BLOB NOT NULL,"
         " PRIMARY KEY (x, z, lod)) WITHOUT ROWID");
    Statement put(db_, "INSERT OR REPLACE INTO metadata (name, value) VALUES (?, ?)");
    const auto set = [&](const std::string& k, const std::string& v) {
        sqlite3_reset(put.get());
        sqlite3_bind_text(put.get(), 1, k.c_str(), -1, SQLITE_TRANSIENT);
        sqlite3_bind_text(put.get(), 2, v.c_str(), -1, SQLITE_TRANSIENT);
        put.step();
    };
    set("format_version", std::to_string(kCacheFormatVersion));
    set("generator_version", std::to_string(kGeneratorVersion));
    set("world", to_canonical_toml(params));
    set("world_hash", hash_hex(params_hash(params)));
    set("created", std::to_string(std::chrono::duration_cast<std::chrono::seconds>(std::chrono::system_clock::now().time_since_epoch()).count()));
    exec("COMMIT");
}

std::string TileCache::metadata(const std::string& name) {
    Statement q(db_, "SELECT value FROM metadata WHERE name = ?");
    sqlite3_bind_text(q.get(), 1, name.c_str(), -1, SQLITE_TRANSIENT);
    if (!q.step()) return "";
    return reinterpret_cast<const char*>(sqlite3_column_text(q.get(), 0));
}

void TileCache::read_metadata() {
    const std::string version = metadata("format_version");
    if (version != std::to_string(kCacheFormatVersion))
        throw Error("cache '" + path_ + "' has format version '" + version + "', expected " + std::to_string(kCacheFormatVersion));
    world_toml_ = metadata("world");
    world_hash_ = std::stoull(metadata("world_hash"), nullptr, 16);
}

std::optional<std::vector<uint8_t>> TileCache::get(TileKey k) {
    Statement q(db_, "SELECT data FROM tiles WHERE x = ? AND z = ? AND lod = ?");
    sqlite3_bind_int64(q.get(), 1, k.x);
    sqlite3_bind_int64(q.get(), 2, k.z);
    sqlite3_bind_int(q.get(), 3, k.level);
    if (!q.step()) return std::nullopt;
    const auto* p = static_cast<const uint8_t*>(sqlite3_column_blob(q.get(), 0));
    return std::vector<uint8_t>(p, p + sqlite3_column_bytes(q.get(), 0));
}

void TileCache::put(const std::vector<std::pair<TileKey, std::vector<uint8_t>>>& batch) {
    if (batch.empty()) return;
    exec("BEGIN IMMEDIATE");
    try {
        Statement ins(db_, "INSERT OR REPLACE INTO tiles (x, z, lod, data) VALUES (?, ?, ?, ?)");
        for (const auto& [k, data] : batch) {
            sqlite3_reset(ins.get());
            sqlite3_bind_int64(ins.get(), 1, k.x);
            sqlite3_bind_int64(ins.get(), 2, k.z);
            sqlite3_bind_int(ins.get(), 3, k.level);
            sqlite3_bind_blob(ins.get(), 4, data.data(), static_cast<int>(data.size()), SQLITE_STATIC);
            ins.step();
        }
        exec("COMMIT");
    } catch (const Error& e) {
        sqlite3_exec(db_, "ROLLBACK", nullptr, nullptr, nullptr);
        throw Error("cannot write to cache '" + path_ + "' (disk full or read-only?): " + e.what());
    }
}

std::vector<TileKey> TileCache::keys() {
    Statement q(db_, "SELECT lod, x, z FROM tiles ORDER BY lod, x, z");
    std::vector<TileKey> out;
    while (q.step())
        out.push_back({sqlite3_column_int(q.get(), 0), sqlite3_column_int64(q.get(), 1), sqlite3_column_int64(q.get(), 2)});
    return out;
}

uint64_t TileCache::count() {
    Statement q(db_, "SELECT count(*) FROM tiles");
    q.step();
    return static_cast<uint64_t>(sqlite3_column_int64(q.get(), 0));
}

uint64_t TileCache::data_bytes() {
    Statement q(db_, "SELECT coalesce(sum(length(data)), 0) FROM tiles");
    q.step();
    return static_cast<uint64_t>(sqlite3_column_int64(q.get(), 0));
}

} // namespace patchwork
