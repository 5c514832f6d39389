#include "patchwork/tile_cache.hpp"

#include "patchwork/error.hpp"

#include <sqlite3.h>

#include <unistd.h>

#include <cerrno>
#include <charconv>
#include <chrono>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <fstream>

namespace patchwork {

namespace {

// 1: tiles, metadata, requests; 2: and contents (read as 1 without content rows).
constexpr int kCacheFormatVersion = 2;

// What a failed prepare says, naming the file: a damaged cache can lack a table or index.
std::string cannot_prepare(sqlite3* db) {
    const char* file = sqlite3_db_filename(db, "main");
    return "cache '" + std::string(file && *file ? file : "(in memory)") + "': SQLite cannot prepare a statement: " + sqlite3_errmsg(db);
}

// A prepared statement, finalised with its owner.
class Statement {
public:
    Statement(sqlite3* db, const char* sql) : db_(db) {
        if (sqlite3_prepare_v2(db, sql, -1, &st_, nullptr) != SQLITE_OK)
            throw Error(cannot_prepare(db));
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
    bool is_integer(int column) { return sqlite3_column_type(st_, column) == SQLITE_INTEGER; }
    // A column as text for messages ("NULL" for NULL), at most 40 characters.
    std::string shown(int column) {
        if (sqlite3_column_type(st_, column) == SQLITE_NULL) return "NULL";
        const auto* t = reinterpret_cast<const char*>(sqlite3_column_text(st_, column));
        std::string s = t ? std::string(t, std::min<size_t>(40, std::strlen(t))) : "?";
        return sqlite3_column_type(st_, column) == SQLITE_INTEGER ? s : "'" + s + "'";
    }

private:
    sqlite3* db_;
    sqlite3_stmt* st_ = nullptr;
};

// The first bytes of an SQLite file, and its byte 18: 2 when the file is in WAL mode.
struct FileHeader {
    bool sqlite = false;
    bool wal = false;
    bool empty = false;
};

FileHeader read_header(const std::string& path) {
    FileHeader h;
    std::ifstream in(path, std::ios::binary);
    char b[100] = {};
    in.read(b, sizeof b);
    h.empty = in.gcount() == 0;
    h.sqlite = in.gcount() == 100 && std::memcmp(b, "SQLite format 3", 16) == 0;
    h.wal = h.sqlite && b[18] == 2;
    return h;
}

// A file: URI for sqlite3_open_v2 (SQLITE_OPEN_URI); '%', '?' and '#' are escaped.
std::string file_uri(const std::string& path, const char* query) {
    std::string uri = "file:";
    for (char c : path) {
        if (c == '%' || c == '?' || c == '#') {
            char buf[4];
            std::snprintf(buf, sizeof buf, "%%%02X", static_cast<unsigned char>(c));
            uri += buf;
        } else uri += c;
    }
    return uri + "?" + query;
}

bool parse_u64(const std::string& s, uint64_t& out, int base) {
    const auto r = std::from_chars(s.data(), s.data() + s.size(), out, base);
    return !s.empty() && r.ec == std::errc() && r.ptr == s.data() + s.size();
}

} // namespace


void TileCache::exec(const char* sql) {
    char* err = nullptr;
    if (sqlite3_exec(db_, sql, nullptr, nullptr, &err) != SQLITE_OK) {
        const std::string msg = err ? err : sqlite3_errmsg(db_);
        sqlite3_free(err);
        throw Error("cache '" + path_ + "': " + msg);
    }
}

void TileCache::open(const std::string& path, Mode mode) {
    path_ = path;
    namespace fs = std::filesystem;
    std::error_code ec;
    const fs::file_status st = fs::status(path, ec);
    const bool exists = fs::exists(st);
    if (exists && !fs::is_regular_file(st)) throw Error("cannot open cache '" + path + "': not a regular file");
    if (!exists && mode == Mode::ReadOnly) throw Error("cannot open cache '" + path + "': no such file");
    const FileHeader header = exists ? read_header(path) : FileHeader{false, false, true};
    if (!header.sqlite && !header.empty) throw Error("'" + path + "' is not a Patchwork tile cache (not an SQLite database)");
    if (!header.sqlite && mode == Mode::ReadOnly) throw Error("'" + path + "' is not a Patchwork tile cache (an empty file)");

    int rc;
    if (mode == Mode::ReadOnly) {
        // A read-only connection to a WAL file creates -wal and -shm beside it and cannot remove
        // them. No -wal file means no writer has it open: read it as immutable, creating nothing.
        const bool immutable = header.wal && !fs::exists(path + "-wal", ec);
        const std::string uri = file_uri(path, immutable ? "mode=ro&immutable=1" : "mode=ro");
        rc = sqlite3_open_v2(uri.c_str(), &db_, SQLITE_OPEN_READONLY | SQLITE_OPEN_URI | SQLITE_OPEN_NOMUTEX, nullptr);
    } else {
        rc = sqlite3_open_v2(path.c_str(), &db_, SQLITE_OPEN_READWRITE | SQLITE_OPEN_CREATE | SQLITE_OPEN_NOMUTEX, nullptr);
    }
    if (rc != SQLITE_OK) {
        const std::string msg = db_ ? sqlite3_errmsg(db_) : "out of memory";
        close();
        throw Error("cannot open cache '" + path + "': " + msg);
    }
    sqlite3_busy_timeout(db_, 10000);
}

std::optional<std::string> TileCache::why_not_writable(const std::string& path) {
    namespace fs = std::filesystem;
    std::error_code ec;
    const fs::path p(path);
    const fs::path dir = p.has_parent_path() ? p.parent_path() : fs::path(".");
    if (fs::exists(p, ec) && ::access(path.c_str(), W_OK) != 0) return std::string(std::strerror(errno));
    if (!fs::is_directory(dir, ec)) return "its directory '" + dir.string() + "' does not exist";
    if (::access(dir.c_str(), W_OK) != 0) return std::string(std::strerror(errno)) + " (its directory '" + dir.string() + "')";
    return std::nullopt;
}

bool TileCache::has_table(const char* name) {
    try {
        Statement q(db_, "SELECT count(*) FROM sqlite_master WHERE type='table' AND name=?");
        sqlite3_bind_text(q.get(), 1, name, -1, SQLITE_STATIC);
        q.step();
        return sqlite3_column_int(q.get(), 0) > 0;
    } catch (const Error& e) {
        throw Error("'" + path_ + "' is not a Patchwork tile cache (" + e.what() + ")");
    }
}

TileCache::TileCache(const std::string& path, const WorldParams& params, Mode mode, bool force_new) {
    open(path, mode);
    try {
        const auto start_afresh = [&] {
            exec("BEGIN IMMEDIATE");
            exec("DROP TABLE IF EXISTS tiles");
            exec("DROP TABLE IF EXISTS metadata");
            exec("DROP TABLE IF EXISTS requests");
            exec("COMMIT");
            init_schema(params);
            read_metadata();
        };
        if (!has_table("metadata")) {
            if (mode == Mode::ReadOnly) throw Error("'" + path + "' is not a Patchwork tile cache (no metadata table)");
            int objects = 0;
            {
                Statement any(db_, "SELECT count(*) FROM sqlite_master");
                any.step();
                objects = sqlite3_column_int(any.get(), 0);
            }
            if (objects > 0 && !force_new)
                throw Error("'" + path + "' is an SQLite database but not a Patchwork tile cache (use --force-new to replace its contents)");
            if (objects == 0) {
                // A new database: in WAL mode from its first transaction, so that the schema's
                // commit needs neither a rollback journal nor its four fsyncs (1-2 ms of a
                // bake's set-up on this project's VM).
                exec("PRAGMA journal_mode=WAL");
                exec("PRAGMA synchronous=NORMAL");
            }
            if (force_new) {
                start_afresh();
            } else {
                init_schema(params);
                read_metadata();
            }
        } else {
            try {
                read_metadata();
            } catch (const Error&) {
                if (!force_new || mode == Mode::ReadOnly) throw;
                start_afresh();
            }
        }
        const uint64_t want = params_hash(params);
        if (world_hash_ != want || generator_version_ != kGeneratorVersion) {
            const std::string why = world_hash_ != want
                                        ? "was made for world " + hash_hex(world_hash_) + ", not this world " + hash_hex(want)
                                        : "holds tiles of generator version " + std::to_string(generator_version_) + ", not this version " +
                                              std::to_string(kGeneratorVersion);
            if (!force_new || mode == Mode::ReadOnly) throw Error("cache '" + path + "' " + why + " (use --force-new to start a fresh cache there)");
            start_afresh();
        }
        if (mode == Mode::ReadWrite) {
            // Only now, once the cache is accepted, does anything about the file change.
            exec("PRAGMA journal_mode=WAL");
            exec("PRAGMA synchronous=NORMAL");
            exec("CREATE TABLE IF NOT EXISTS requests (x0 INTEGER NOT NULL, x1 INTEGER NOT NULL, z0 INTEGER NOT NULL, z1 INTEGER NOT NULL,"
                 " level_min INTEGER NOT NULL, level_max INTEGER NOT NULL, shard_k INTEGER NOT NULL, shard_n INTEGER NOT NULL,"
                 " PRIMARY KEY (x0, x1, z0, z1, level_min, level_max, shard_k, shard_n)) WITHOUT ROWID");
            if (!has_contents_) add_contents_table();
            writer_ = true;
        }
    } catch (...) {
        close();
        throw;
    }
}

TileCache TileCache::open_existing(const std::string& path, Mode mode) {
    TileCache c;
    c.open(path, mode);
    try {
        if (!c.has_table("metadata")) throw Error("'" + path + "' is not a Patchwork tile cache (no metadata table)");
        c.read_metadata();
    } catch (...) {
        c.close();
        throw;
    }
    return c;
}

void TileCache::close() {
    if (!db_) return;
    sqlite3_finalize(get_tile_);
    sqlite3_finalize(get_contents_);
    get_tile_ = get_contents_ = nullptr;
    if (in_transaction_) sqlite3_exec(db_, "ROLLBACK", nullptr, nullptr, nullptr);
    if (writer_) {
        // Back to one file at rest. Fails harmlessly (stays WAL) while readers have it open:
        // do not wait for them.
        sqlite3_busy_timeout(db_, 0);
        sqlite3_exec(db_, "PRAGMA journal_mode=DELETE", nullptr, nullptr, nullptr);
    }
    sqlite3_close(db_);
    db_ = nullptr;
}

TileCache::~TileCache() { close(); }

TileCache::TileCache(TileCache&& o) noexcept
    : db_(std::exchange(o.db_, nullptr)), get_tile_(std::exchange(o.get_tile_, nullptr)), get_contents_(std::exchange(o.get_contents_, nullptr)),
      path_(std::move(o.path_)), world_(std::move(o.world_)), world_toml_(std::move(o.world_toml_)),
      world_hash_(o.world_hash_), generator_version_(o.generator_version_), writer_(o.writer_), has_contents_(o.has_contents_),
      in_transaction_(o.in_transaction_) {}

// A format-1 cache becomes format 2: the contents table and the version, in one transaction.
void TileCache::add_contents_table() {
    exec("BEGIN IMMEDIATE");
    try {
        exec("CREATE TABLE IF NOT EXISTS contents (x INTEGER NOT NULL, z INTEGER NOT NULL, lod INTEGER NOT NULL, encoding TEXT NOT NULL,"
             " hash INTEGER NOT NULL, data BLOB NOT NULL, PRIMARY KEY (x, z, lod, encoding)) WITHOUT ROWID");
        exec("INSERT OR REPLACE INTO metadata (name, value) VALUES ('format_version', '2')");
        exec("COMMIT");
    } catch (const Error& e) {
        sqlite3_exec(db_, "ROLLBACK", nullptr, nullptr, nullptr);
        throw Error("cannot add the contents table to cache '" + path_ + "': " + e.what());
    }
    has_contents_ = true;
}

void TileCache::init_schema(const WorldParams& params) {
    exec("BEGIN IMMEDIATE");
    exec("CREATE TABLE IF NOT EXISTS metadata (name TEXT PRIMARY KEY, value TEXT NOT NULL)");
    exec("CREATE TABLE IF NOT EXISTS tiles (x INTEGER NOT NULL, z INTEGER NOT NULL, lod INTEGER NOT NULL, data BLOB NOT NULL,"
         " PRIMARY KEY (x, z, lod)) WITHOUT ROWID");
    exec("CREATE TABLE IF NOT EXISTS contents (x INTEGER NOT NULL, z INTEGER NOT NULL, lod INTEGER NOT NULL, encoding TEXT NOT NULL,"
         " hash INTEGER NOT NULL, data BLOB NOT NULL, PRIMARY KEY (x, z, lod, encoding)) WITHOUT ROWID");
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
    if (!q.step() || sqlite3_column_type(q.get(), 0) == SQLITE_NULL) return "";
    const auto* text = reinterpret_cast<const char*>(sqlite3_column_text(q.get(), 0));
    return text ? std::string(text, static_cast<size_t>(sqlite3_column_bytes(q.get(), 0))) : "";
}

void TileCache::read_metadata() {
    const auto damaged = [&](const std::string& why) { return Error("cache '" + path_ + "' has damaged metadata: " + why); };
    std::string version;
    try {
        version = metadata("format_version");
    } catch (const Error& e) {
        throw damaged(e.what());
    }
    if (version != "1" && version != std::to_string(kCacheFormatVersion))
        throw Error("cache '" + path_ + "' has format version '" + version.substr(0, 40) + "', expected 1 or " + std::to_string(kCacheFormatVersion));
    if (!has_table("tiles")) throw Error("cache '" + path_ + "' is damaged: it has no tiles table");
    has_contents_ = has_table("contents");
    if (version != "1" && !has_contents_) throw damaged("format version " + version + " without its contents table");
    uint64_t generator = 0;
    if (const std::string g = metadata("generator_version"); !parse_u64(g, generator, 10) || generator > UINT32_MAX)
        throw damaged("generator_version '" + g.substr(0, 40) + "' is not a version number");
    generator_version_ = static_cast<uint32_t>(generator);
    world_toml_ = metadata("world");
    if (world_toml_.empty()) throw damaged("no stored world");
    try {
        world_ = parse_world_toml(world_toml_, path_ + " (metadata 'world')");
        world_.validate();
    } catch (const Error& e) {
        throw damaged(std::string("its stored world is invalid: ") + e.what());
    }
    const std::string stored_hash = metadata("world_hash");
    if (stored_hash.size() != 16 || !parse_u64(stored_hash, world_hash_, 16))
        throw damaged("world_hash '" + stored_hash.substr(0, 40) + "' is not 16 hex digits");
    if (world_hash_ != params_hash(world_))
        throw damaged("world_hash " + stored_hash + " is not the hash of its stored world (" + hash_hex(params_hash(world_)) + ")");
}

namespace {

// A statement kept by its owner: prepared the first time, reset (and its bindings cleared) for
// every use after.
sqlite3_stmt* reuse(sqlite3* db, sqlite3_stmt*& st, const char* sql) {
    if (!st && sqlite3_prepare_v2(db, sql, -1, &st, nullptr) != SQLITE_OK)
        throw Error(cannot_prepare(db));
    sqlite3_reset(st);
    sqlite3_clear_bindings(st);
    return st;
}

bool step(sqlite3* db, sqlite3_stmt* st) {
    const int rc = sqlite3_step(st);
    if (rc == SQLITE_ROW) return true;
    if (rc == SQLITE_DONE) return false;
    throw Error(std::string("SQLite: ") + sqlite3_errmsg(db));
}

} // namespace

std::optional<std::vector<uint8_t>> TileCache::get(TileKey k) {
    sqlite3_stmt* q = reuse(db_, get_tile_, "SELECT data FROM tiles WHERE x = ? AND z = ? AND lod = ?");
    sqlite3_bind_int64(q, 1, k.x);
    sqlite3_bind_int64(q, 2, k.z);
    sqlite3_bind_int(q, 3, k.level);
    if (!step(db_, q)) return std::nullopt;
    if (sqlite3_column_type(q, 0) != SQLITE_BLOB) return std::vector<uint8_t>{};
    const auto* p = static_cast<const uint8_t*>(sqlite3_column_blob(q, 0));
    const int n = sqlite3_column_bytes(q, 0);
    std::vector<uint8_t> out = p ? std::vector<uint8_t>(p, p + n) : std::vector<uint8_t>{};
    sqlite3_reset(q);
    return out;
}

std::vector<ContentRow> TileCache::get_contents(TileKey k) {
    std::vector<ContentRow> out;
    if (!has_contents_) return out;
    sqlite3_stmt* q = reuse(db_, get_contents_, "SELECT encoding, hash, data FROM contents WHERE x = ? AND z = ? AND lod = ?");
    sqlite3_bind_int64(q, 1, k.x);
    sqlite3_bind_int64(q, 2, k.z);
    sqlite3_bind_int(q, 3, k.level);
    while (step(db_, q)) {
        ContentRow r;
        const auto* e = reinterpret_cast<const char*>(sqlite3_column_text(q, 0));
        r.encoding = e ? std::string(e, static_cast<size_t>(sqlite3_column_bytes(q, 0))) : std::string();
        const auto damaged = [&](const char* why) {
            sqlite3_reset(q);
            return Error("cache '" + path_ + "': the " + r.encoding.substr(0, 40) + " content row of " + describe(k) + " " + why);
        };
        if (sqlite3_column_type(q, 1) != SQLITE_INTEGER || sqlite3_column_type(q, 2) != SQLITE_BLOB) throw damaged("is not a hash and a blob");
        const auto* p = static_cast<const uint8_t*>(sqlite3_column_blob(q, 2));
        const int n = sqlite3_column_bytes(q, 2);
        if (p) r.data.assign(p, p + n);
        r.hash = static_cast<uint64_t>(sqlite3_column_int64(q, 1));
        if (r.hash != hash_bytes(r.data.data(), r.data.size())) throw damaged("does not match its hash");
        out.push_back(std::move(r));
    }
    sqlite3_reset(q);
    return out;
}

void TileCache::put_contents(const std::vector<StoredContent>& batch) {
    if (batch.empty()) return;
    if (!has_contents_) throw Error("cache '" + path_ + "' is open read-only: no content can be stored");
    const bool own = !in_transaction_;
    try {
        if (own) exec("BEGIN IMMEDIATE");
        Statement ins(db_, "INSERT OR REPLACE INTO contents (x, z, lod, encoding, hash, data) VALUES (?, ?, ?, ?, ?, ?)");
        for (const StoredContent& c : batch) {
            sqlite3_reset(ins.get());
            sqlite3_bind_int64(ins.get(), 1, c.key.x);
            sqlite3_bind_int64(ins.get(), 2, c.key.z);
            sqlite3_bind_int(ins.get(), 3, c.key.level);
            sqlite3_bind_text(ins.get(), 4, c.encoding.c_str(), static_cast<int>(c.encoding.size()), SQLITE_STATIC);
            sqlite3_bind_int64(ins.get(), 5, static_cast<sqlite3_int64>(hash_bytes(c.data.data(), c.data.size())));
            sqlite3_bind_blob(ins.get(), 6, c.data.data(), static_cast<int>(c.data.size()), SQLITE_STATIC);
            ins.step();
        }
        if (own) exec("COMMIT");
    } catch (const Error& e) {
        if (own) sqlite3_exec(db_, "ROLLBACK", nullptr, nullptr, nullptr);
        throw Error("cannot write to cache '" + path_ + "' (disk full or read-only?): " + e.what());
    }
}

std::vector<ContentRowKey> TileCache::content_keys(std::vector<std::string>* bad_rows) {
    std::vector<ContentRowKey> out;
    if (!has_contents_) return out;
    Statement q(db_, "SELECT lod, x, z, encoding FROM contents ORDER BY lod, x, z, encoding");
    while (q.step()) {
        std::string why;
        const int64_t level = q.is_integer(0) ? sqlite3_column_int64(q.get(), 0) : -1;
        const int64_t x = sqlite3_column_int64(q.get(), 1), z = sqlite3_column_int64(q.get(), 2);
        const auto* e = reinterpret_cast<const char*>(sqlite3_column_text(q.get(), 3));
        if (!q.is_integer(0) || !q.is_integer(1) || !q.is_integer(2)) why = "its key is not three integers";
        else if (level < 0 || level > kMaxLevel) why = "its level is outside [0, " + std::to_string(kMaxLevel) + "]";
        else if (const int64_t limit = max_tile_coord(static_cast<int>(level)); x < -limit || x > limit || z < -limit || z > limit)
            why = "its x or z is outside the world";
        else if (sqlite3_column_type(q.get(), 3) != SQLITE_TEXT || !e) why = "its encoding is not text";
        if (why.empty()) {
            out.push_back({{static_cast<int>(level), x, z}, std::string(e, static_cast<size_t>(sqlite3_column_bytes(q.get(), 3)))});
            continue;
        }
        const std::string row = "content row (lod " + q.shown(0) + ", x " + q.shown(1) + ", z " + q.shown(2) + ", encoding " + q.shown(3) + "): " + why;
        if (!bad_rows) throw Error("cache '" + path_ + "' is damaged: " + row);
        bad_rows->push_back(row);
    }
    return out;
}

uint64_t TileCache::content_count() {
    if (!has_contents_) return 0;
    Statement q(db_, "SELECT count(*) FROM contents");
    q.step();
    return static_cast<uint64_t>(sqlite3_column_int64(q.get(), 0));
}

uint64_t TileCache::content_bytes() {
    if (!has_contents_) return 0;
    Statement q(db_, "SELECT coalesce(sum(length(data)), 0) FROM contents");
    q.step();
    return static_cast<uint64_t>(sqlite3_column_int64(q.get(), 0));
}

void TileCache::begin() {
    try {
        exec("BEGIN IMMEDIATE");
    } catch (const Error& e) {
        throw Error("cannot write to cache '" + path_ + "' (disk full, read-only, or another writer?): " + e.what());
    }
    in_transaction_ = true;
}

void TileCache::commit() {
    try {
        exec("COMMIT");
    } catch (const Error& e) {
        throw Error("cannot write to cache '" + path_ + "' (disk full or read-only?): " + e.what());
    }
    in_transaction_ = false;
}

void TileCache::rollback() {
    sqlite3_exec(db_, "ROLLBACK", nullptr, nullptr, nullptr);
    in_transaction_ = false;
}

void TileCache::put(const std::vector<std::pair<TileKey, std::vector<uint8_t>>>& batch) {
    if (batch.empty()) return;
    const bool own = !in_transaction_;
    try {
        if (own) exec("BEGIN IMMEDIATE");
        Statement ins(db_, "INSERT OR REPLACE INTO tiles (x, z, lod, data) VALUES (?, ?, ?, ?)");
        for (const auto& [k, data] : batch) {
            sqlite3_reset(ins.get());
            sqlite3_bind_int64(ins.get(), 1, k.x);
            sqlite3_bind_int64(ins.get(), 2, k.z);
            sqlite3_bind_int(ins.get(), 3, k.level);
            sqlite3_bind_blob(ins.get(), 4, data.data(), static_cast<int>(data.size()), SQLITE_STATIC);
            ins.step();
        }
        if (own) exec("COMMIT");
    } catch (const Error& e) {
        if (own) sqlite3_exec(db_, "ROLLBACK", nullptr, nullptr, nullptr);
        throw Error("cannot write to cache '" + path_ + "' (disk full or read-only?): " + e.what());
    }
}

void TileCache::checkpoint() {
    if (writer_ && !in_transaction_) sqlite3_wal_checkpoint_v2(db_, nullptr, SQLITE_CHECKPOINT_PASSIVE, nullptr, nullptr);
}

std::vector<TileKey> TileCache::keys(std::vector<std::string>* bad_rows) {
    Statement q(db_, "SELECT lod, x, z FROM tiles ORDER BY lod, x, z");
    std::vector<TileKey> out;
    while (q.step()) {
        std::string why;
        const int64_t level = q.is_integer(0) ? sqlite3_column_int64(q.get(), 0) : -1;
        const int64_t x = sqlite3_column_int64(q.get(), 1), z = sqlite3_column_int64(q.get(), 2);
        if (!q.is_integer(0) || !q.is_integer(1) || !q.is_integer(2)) why = "its key is not three integers";
        else if (level < 0 || level > kMaxLevel) why = "its level is outside [0, " + std::to_string(kMaxLevel) + "]";
        else if (const int64_t limit = max_tile_coord(static_cast<int>(level)); x < -limit || x > limit || z < -limit || z > limit)
            why = "its x or z is outside the world";
        if (why.empty()) {
            out.push_back({static_cast<int>(level), x, z});
            continue;
        }
        const std::string row = "tile row (lod " + q.shown(0) + ", x " + q.shown(1) + ", z " + q.shown(2) + "): " + why;
        if (!bad_rows) throw Error("cache '" + path_ + "' is damaged: " + row);
        bad_rows->push_back(row);
    }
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

void TileCache::add_request(const BakeRequest& r) {
    Statement ins(db_, "INSERT OR IGNORE INTO requests (x0, x1, z0, z1, level_min, level_max, shard_k, shard_n) VALUES (?, ?, ?, ?, ?, ?, ?, ?)");
    const int64_t v[8] = {r.region.x0, r.region.x1, r.region.z0, r.region.z1, r.level_min, r.level_max, r.shard_k, r.shard_n};
    for (int k = 0; k < 8; ++k) sqlite3_bind_int64(ins.get(), k + 1, v[k]);
    try {
        ins.step();
    } catch (const Error& e) {
        throw Error("cannot write to cache '" + path_ + "': " + e.what());
    }
}

std::vector<BakeRequest> TileCache::requests() {
    std::vector<BakeRequest> out;
    if (!has_table("requests")) return out;
    Statement q(db_, "SELECT x0, x1, z0, z1, level_min, level_max, shard_k, shard_n FROM requests ORDER BY 1, 2, 3, 4, 5, 6, 8, 7");
    while (q.step()) {
        int64_t v[8];
        for (int k = 0; k < 8; ++k) {
            if (!q.is_integer(k)) throw Error("cache '" + path_ + "' is damaged: a request row holds " + q.shown(k) + " where an integer belongs");
            v[k] = sqlite3_column_int64(q.get(), k);
        }
        BakeRequest r;
        r.region = {v[0], v[1], v[2], v[3]};
        const bool fits = v[4] >= 0 && v[4] <= kMaxLevel && v[5] >= 0 && v[5] <= kMaxLevel && v[6] >= 0 && v[6] <= UINT32_MAX && v[7] >= 0 &&
                          v[7] <= UINT32_MAX;
        r.level_min = fits ? static_cast<int>(v[4]) : -1;
        r.level_max = fits ? static_cast<int>(v[5]) : -1;
        r.shard_k = fits ? static_cast<uint32_t>(v[6]) : 0;
        r.shard_n = fits ? static_cast<uint32_t>(v[7]) : 0;
        if (const std::string why = r.problem(); !why.empty()) throw Error("cache '" + path_ + "' is damaged: a request row has " + why);
        out.push_back(r);
    }
    return out;
}

} // namespace patchwork
