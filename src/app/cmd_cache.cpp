// patchwork cache info|verify|merge: look into, check and combine tile caches.
#include "cli/command_line.hpp"
#include "app/commands.hpp"

#include "patchwork/build_tile.hpp"
#include "patchwork/cached_tile.hpp"
#include "patchwork/tile_cache.hpp"
#include "patchwork/tile_glb.hpp"
#include "tiles3d/gzip.hpp"
#include "tiles3d/implicit_tileset.hpp"

#include <algorithm>
#include <cerrno>
#include <cinttypes>
#include <cstdio>
#include <cstring>
#include <ctime>
#include <filesystem>
#include <map>
#include <optional>
#include <set>
#include <unistd.h>

namespace patchwork::cli {

namespace {

// Prints what each bake of `requests` asked for against the stored keys, one line per region,
// and returns the descriptions of the incomplete ones ("; and "-joined; empty when complete).
std::string print_coverage(const char* prefix, const std::vector<BakeRequest>& requests, const std::vector<TileKey>& keys) {
    std::string incomplete;
    for (const RequestCoverage& c : coverage(requests, keys)) {
        std::printf("%s%s\n", prefix, c.describe().c_str());
        if (!c.complete()) incomplete += (incomplete.empty() ? "" : "; and ") + c.describe();
    }
    return incomplete;
}

int info(const std::string& file) {
    TileCache c = TileCache::open_existing(file, TileCache::Mode::ReadOnly);
    const uint64_t n = c.count(), bytes = c.data_bytes();
    std::vector<std::string> bad_rows;
    const auto keys = c.keys(&bad_rows);
    std::printf("%s\n  world          %s (generator version %u)\n  created        %s (unix time)\n  tiles          %" PRIu64 "\n",
                c.path().c_str(), hash_hex(c.world_hash()).c_str(), c.generator_version(), c.metadata("created").c_str(), n);
    std::printf("  tile data      %" PRIu64 " bytes (%.0f bytes per tile)\n", bytes, n ? static_cast<double>(bytes) / static_cast<double>(n) : 0.0);
    if (const uint64_t rows = c.content_count()) {
        std::set<std::string> encodings;
        for (const ContentRowKey& k : c.content_keys(&bad_rows)) encodings.insert(k.encoding);
        std::string names;
        for (const std::string& e : encodings) names += (names.empty() ? "" : ", ") + e;
        std::printf("  contents       %" PRIu64 " rows, %" PRIu64 " bytes (%s)\n", rows, c.content_bytes(), names.c_str());
    }
    // Keys come sorted by level: one line per level, with its bounds in that level's tiles.
    for (size_t a = 0; a < keys.size();) {
        const int level = keys[a].level;
        int64_t x0 = keys[a].x, x1 = x0, z0 = keys[a].z, z1 = z0;
        size_t b = a;
        for (; b < keys.size() && keys[b].level == level; ++b)
            x0 = std::min(x0, keys[b].x), x1 = std::max(x1, keys[b].x), z0 = std::min(z0, keys[b].z), z1 = std::max(z1, keys[b].z);
        std::printf("  level %-2d       %zu tiles, bounds %" PRId64 ":%" PRId64 ",%" PRId64 ":%" PRId64 "\n", level, b - a, x0, x1, z0, z1);
        a = b;
    }
    if (!bad_rows.empty()) std::printf("  damaged rows   %zu (run 'patchwork cache verify')\n", bad_rows.size());
    const std::vector<BakeRequest> requests = c.requests();
    if (requests.empty()) std::printf("  requested      (not recorded)\n");
    print_coverage("  requested      ", requests, keys);
    return 0;
}

struct ContentCheck {
    uint64_t good = 0, bad = 0;
};

// Every content row: its key has a tile row, its encoding is one this version writes, its bytes
// match their stored hash (get_contents refuses them otherwise), and a gzip row holds gzip. With
// `regenerate`, each is also what the tile row gives now: the GLB made again, the gzip
// unpacked to it.
ContentCheck verify_contents(TileCache& c, const Terrain& terrain, const std::vector<TileKey>& tiles, bool regenerate) {
    ContentCheck r;
    std::vector<std::string> bad_rows;
    const std::vector<ContentRowKey> keys = c.content_keys(&bad_rows);
    for (const std::string& row : bad_rows) std::printf("bad %s\n", row.c_str());
    r.bad += bad_rows.size();
    const std::set<TileKey> stored(tiles.begin(), tiles.end());
    const ImplicitTileset tileset(terrain, ImplicitTileset::kDefaultRootLevel);  // content options: the world and the level only
    std::map<std::string, TileCompression> known;
    for (const TileCompression k : {TileCompression::Meshopt, TileCompression::None}) known[encoding_name(k)] = k, known[encoding_name(k) + ".gz"] = k;
    std::optional<TileKey> read;
    std::vector<ContentRow> rows;
    std::string unreadable;  // why the rows of `read` could not be read, if they could not
    for (const ContentRowKey& k : keys) {
        try {
            if (!stored.count(k.key)) throw Error("no tile row of its own");
            const auto kind = known.find(k.encoding);
            if (kind == known.end()) throw Error("an encoding this version does not write (is the cache from another version?)");
            if (read != k.key) {
                read = k.key, unreadable.clear(), rows.clear();
                try {
                    rows = c.get_contents(k.key);
                } catch (const Error& e) {
                    unreadable = e.what();
                }
            }
            if (!unreadable.empty()) throw Error("unreadable with a damaged row of its tile: " + unreadable);
            const auto row = std::find_if(rows.begin(), rows.end(), [&](const ContentRow& x) { return x.encoding == k.encoding; });
            if (row == rows.end()) throw Error("vanished while read");
            const bool gz = k.encoding.size() > 3 && k.encoding.compare(k.encoding.size() - 3, 3, ".gz") == 0;
            const std::vector<uint8_t> bytes = gz ? gzip_decompressed(row->data, 1u << 30) : row->data;
            if (regenerate) {
                std::string why;
                const std::optional<std::vector<uint8_t>> tile_row = c.get(k.key);
                const std::optional<Tile> t = tile_row ? decode_cached_tile(*tile_row, k.key, &why) : std::nullopt;
                if (!t) throw Error("its tile row is damaged: " + why);
                if (tile_glb(*t, tileset.content_options(k.key.level, kind->second)) != bytes) throw Error("differs from the GLB its tile gives");
            }
            ++r.good;
        } catch (const Error& e) {
            ++r.bad;
            std::printf("bad %s content row of %s: %s\n", k.encoding.c_str(), describe(k.key).c_str(), e.what());
        }
    }
    return r;
}

int verify(const std::string& file, bool regenerate) {
    TileCache c = TileCache::open_existing(file, TileCache::Mode::ReadOnly);
    const Terrain terrain(c.world());
    uint64_t good = 0, bad = 0;
    std::vector<std::string> bad_rows;
    const std::vector<TileKey> keys = c.keys(&bad_rows);
    for (const std::string& row : bad_rows) std::printf("bad %s\n", row.c_str());
    bad += bad_rows.size();
    for (const TileKey& k : keys) {
        const auto row = c.get(k);
        try {
            std::string why;
            const std::optional<Tile> cached = row ? decode_cached_tile(*row, k, &why) : std::nullopt;
            if (!cached) throw Error(why);
            const Tile& t = *cached;
            if (regenerate) {
                BuildContext ctx;
                if (build_tile(terrain, k, ctx).canonical_encoding() != t.canonical_encoding())
                    throw Error("differs from a fresh build");
            }
            ++good;
        } catch (const Error& e) {
            ++bad;
            std::printf("bad %s: %s\n", describe(k).c_str(), e.what());
        }
    }
    const ContentCheck contents = verify_contents(c, terrain, keys, regenerate);
    if (c.generator_version() != kGeneratorVersion) {
        ++bad;
        std::printf("bad metadata: the cache was made by generator version %u (this is version %u): its tiles are stale\n",
                    c.generator_version(), kGeneratorVersion);
    }
    const bool complete = print_coverage("requested: ", c.requests(), keys).empty();
    const std::string content_line = contents.good + contents.bad == 0 ? ""
                                     : ", " + std::to_string(contents.good) + " content rows good, " + std::to_string(contents.bad) + " bad";
    std::printf("%s: %" PRIu64 " tiles good, %" PRIu64 " bad%s%s%s\n", c.path().c_str(), good, bad, content_line.c_str(),
                regenerate ? " (compared with fresh builds)" : "", complete ? "" : "; tiles missing (above)");
    return bad || contents.bad || !complete ? 1 : 0;
}

// `files`: OUT, then the inputs.
int merge(const std::vector<std::string>& files, bool require_complete) {
    namespace fs = std::filesystem;
    const std::string& out_path = files[0];
    std::error_code ec;
    for (size_t k = 1; k < files.size(); ++k)
        if (fs::equivalent(out_path, files[k], ec))
            throw UsageError("'" + files[k] + "' is both the output and an input");

    // Everything is checked before OUT is touched: the inputs' metadata, their worlds, their keys.
    std::vector<TileCache> inputs;
    for (size_t k = 1; k < files.size(); ++k) inputs.push_back(TileCache::open_existing(files[k], TileCache::Mode::ReadOnly));
    for (const TileCache& in : inputs) {
        if (in.world_hash() != inputs[0].world_hash())
            throw Error("cannot merge '" + in.path() + "' (world " + hash_hex(in.world_hash()) + ") with '" + inputs[0].path() + "' (world " +
                        hash_hex(inputs[0].world_hash()) + "): different world parameters");
        if (in.generator_version() != kGeneratorVersion)
            throw Error("cannot merge '" + in.path() + "': its tiles are of generator version " + std::to_string(in.generator_version()) +
                        ", this is version " + std::to_string(kGeneratorVersion));
    }
    std::vector<std::vector<TileKey>> input_keys;
    std::vector<BakeRequest> requests;
    std::vector<TileKey> all_keys;
    for (TileCache& in : inputs) {
        input_keys.push_back(in.keys());
        all_keys.insert(all_keys.end(), input_keys.back().begin(), input_keys.back().end());
        for (const BakeRequest& r : in.requests()) requests.push_back(r);
    }
    const bool out_exists = fs::exists(out_path, ec);
    if (out_exists) {
        TileCache existing = TileCache::open_existing(out_path, TileCache::Mode::ReadOnly);
        const auto keys = existing.keys();
        all_keys.insert(all_keys.end(), keys.begin(), keys.end());
        for (const BakeRequest& r : existing.requests()) requests.push_back(r);
    }
    std::sort(all_keys.begin(), all_keys.end());
    all_keys.erase(std::unique(all_keys.begin(), all_keys.end()), all_keys.end());
    if (requests.empty()) {
        if (require_complete) throw Error("--require-complete: no input records what its bake asked for, so completeness is unknown; nothing was written");
        std::fprintf(stderr, "cache merge: warning: no input records what its bake asked for: completeness unknown\n");
    }
    const std::string missing = print_coverage("requested: ", requests, all_keys);
    if (!missing.empty()) {
        if (require_complete) throw Error("--require-complete: incomplete: " + missing + "; nothing was written");
        std::fprintf(stderr, "cache merge: warning: the result is incomplete: %s\n", missing.c_str());
    }

    // A new OUT is built under a temporary name and renamed into place; an existing one takes
    // the whole merge as one transaction. Either way a failure leaves OUT as it was.
    if (const std::optional<std::string> why = TileCache::why_not_writable(out_path))
        throw Error("cannot write the merged cache '" + out_path + "': " + *why + "; nothing was written");
    const std::string target = out_exists ? out_path : out_path + ".tmp-" + std::to_string(static_cast<long>(::getpid()));
    const auto remove_temp = [&] {
        if (out_exists) return;
        for (const char* suffix : {"", "-wal", "-shm", "-journal"}) fs::remove(target + suffix, ec);
    };
    uint64_t copied = 0, content_rows = 0, now = 0;
    try {
        {
            TileCache out(target, inputs[0].world(), TileCache::Mode::ReadWrite);
            out.begin();
            for (size_t i = 0; i < inputs.size(); ++i) {
                std::vector<std::pair<TileKey, std::vector<uint8_t>>> batch;
                for (const TileKey& k : input_keys[i]) {
                    std::vector<uint8_t> row = *inputs[i].get(k);
                    std::string why;
                    if (!decode_cached_tile(row, k, &why))
                        throw Error("'" + inputs[i].path() + "': " + describe(k) + ": " + why + "; nothing was merged");
                    batch.emplace_back(k, std::move(row));
                    if (batch.size() >= 256) out.put(batch), copied += batch.size(), batch.clear();
                }
                out.put(batch), copied += batch.size();
                // The content rows too, checked against their hashes as they are read.
                std::vector<StoredContent> contents;
                std::optional<TileKey> done;
                for (const ContentRowKey& k : inputs[i].content_keys()) {
                    if (done == k.key) continue;
                    done = k.key;
                    for (ContentRow& r : inputs[i].get_contents(k.key)) contents.push_back({k.key, r.encoding, std::move(r.data)});
                    if (contents.size() >= 256) out.put_contents(contents), content_rows += contents.size(), contents.clear();
                }
                out.put_contents(contents), content_rows += contents.size();
            }
            for (const BakeRequest& r : requests) out.add_request(r);
            out.commit();
            now = out.count();
        }
        if (!out_exists && std::rename(target.c_str(), out_path.c_str()) != 0)
            throw Error("cannot rename '" + target + "' to '" + out_path + "': " + std::strerror(errno));
    } catch (...) {
        remove_temp();
        throw;
    }
    std::printf("merged %" PRIu64 " tiles and %" PRIu64 " content rows from %zu caches into %s (%" PRIu64 " tiles now)\n", copied, content_rows,
                inputs.size(), out_path.c_str(), now);
    return 0;
}

} // namespace

int run_cache(const std::vector<std::string>& argv) {
    CommandLine cl("patchwork", "cache", "Looks into, checks and combines tile caches (patchwork bake's SQLite files).\n");
    std::string info_file, verify_file, out_file;
    std::vector<std::string> in_files;
    bool regenerate = false, require_complete = false;
    CommandLine& info_cmd = cl.subcommand(
        "info", "world, tile count, bytes per tile, bounds per level, and what each bake asked for with what is missing of it");
    info_cmd.positional("FILE", info_file, "a tile cache");
    CommandLine& verify_cmd = cl.subcommand(
        "verify",
        "decodes every tile and checks its checksum; lists each bad tile and each missing one, and exits 1 if there is one");
    verify_cmd.positional("FILE", verify_file, "a tile cache");
    verify_cmd.flag("regenerate", regenerate, "also compare every tile with a fresh build");
    CommandLine& merge_cmd = cl.subcommand(
        "merge",
        "checks every tile of the IN caches and copies them into OUT in one transaction (a new OUT appears only when the merge "
        "succeeds); caches of different worlds or generator versions are refused. It reports what the merged bakes asked "
        "for and did not store (a shard that never ran, a cancelled task)");
    merge_cmd.flag("require-complete", require_complete, "an incomplete result is an error (exit 1) and OUT is left as it was");
    merge_cmd.positional("OUT", out_file, "the merged cache (created, or added to)");
    merge_cmd.positionals("IN", in_files, 1, "the caches to merge");
    if (!cl.parse(argv)) return 0;
    const CommandLine* sub = cl.chosen_subcommand();
    if (sub == &info_cmd) return info(info_file);
    if (sub == &verify_cmd) return verify(verify_file, regenerate);
    std::vector<std::string> files = {out_file};
    files.insert(files.end(), in_files.begin(), in_files.end());
    return merge(files, require_complete);
}

} // namespace patchwork::cli
