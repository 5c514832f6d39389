// patchwork cache info|verify|merge: look into, check and combine tile caches.
#include "cli_args.hpp"
#include "commands.hpp"

#include "patchwork/build_tile.hpp"
#include "patchwork/tile_cache.hpp"
#include "patchwork/tile_codec.hpp"

#include <cinttypes>
#include <cstdio>
#include <ctime>

namespace patchwork::cli {

namespace {

// A cache's own world, from its metadata.
WorldParams world_of(const TileCache& c) { return parse_world_toml(c.world_toml(), c.path() + " (metadata)"); }

int info(const std::vector<std::string>& files) {
    if (files.size() != 1) throw UsageError("usage: patchwork cache info FILE");
    TileCache c = TileCache::open_existing(files[0], TileCache::Mode::ReadOnly);
    const uint64_t n = c.count(), bytes = c.data_bytes();
    const auto keys = c.keys();
    std::printf("%s\n  world          %s (generator version %s)\n  created        %s (unix time)\n  tiles          %" PRIu64 "\n",
                c.path().c_str(), hash_hex(c.world_hash()).c_str(), c.metadata("generator_version").c_str(), c.metadata("created").c_str(), n);
    std::printf("  tile data      %" PRIu64 " bytes (%.0f bytes per tile)\n", bytes, n ? static_cast<double>(bytes) / static_cast<double>(n) : 0.0);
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
    return 0;
}

int verify(const std::vector<std::string>& files, bool regenerate) {
    if (files.size() != 1) throw UsageError("usage: patchwork cache verify FILE [--regenerate]");
    TileCache c = TileCache::open_existing(files[0], TileCache::Mode::ReadOnly);
    const WorldParams params = world_of(c);
    const Terrain terrain(params);
    uint64_t good = 0, bad = 0;
    for (const TileKey& k : c.keys()) {
        const auto row = c.get(k);
        try {
            if (k.level < 0 || k.level > kMaxLevel) throw Error("level outside [0, " + std::to_string(kMaxLevel) + "]");
            const Tile t = decode_tile(*row);
            if (!(t.key == k)) throw Error("the row holds " + describe(t.key));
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
    std::printf("%s: %" PRIu64 " tiles good, %" PRIu64 " bad%s\n", c.path().c_str(), good, bad, regenerate ? " (compared with fresh builds)" : "");
    return bad ? 1 : 0;
}

int merge(const std::vector<std::string>& files) {
    if (files.size() < 2) throw UsageError("usage: patchwork cache merge OUT IN...");
    std::vector<TileCache> inputs;
    for (size_t k = 1; k < files.size(); ++k) inputs.push_back(TileCache::open_existing(files[k], TileCache::Mode::ReadOnly));
    for (const TileCache& in : inputs)
        if (in.world_hash() != inputs[0].world_hash())
            throw Error("cannot merge '" + in.path() + "' (world " + hash_hex(in.world_hash()) + ") with '" + inputs[0].path() + "' (world " +
                        hash_hex(inputs[0].world_hash()) + "): different world parameters");
    TileCache out(files[0], world_of(inputs[0]), TileCache::Mode::ReadWrite);
    uint64_t copied = 0;
    for (TileCache& in : inputs) {
        std::vector<std::pair<TileKey, std::vector<uint8_t>>> batch;
        for (const TileKey& k : in.keys()) {
            batch.emplace_back(k, *in.get(k));
            if (batch.size() >= 256) out.put(batch), copied += batch.size(), batch.clear();
        }
        out.put(batch), copied += batch.size();
    }
    std::printf("merged %" PRIu64 " tiles from %zu caches into %s (%" PRIu64 " tiles now)\n", copied, inputs.size(), files[0].c_str(), out.count());
    return 0;
}

} // namespace

int run_cache(const std::vector<std::string>& argv) {
    if (argv.empty()) throw UsageError("expected a subcommand: info, verify or merge");
    const std::string sub = argv[0];
    std::vector<std::string> files;
    bool regenerate = false;
    for (size_t k = 1; k < argv.size(); ++k) {
        if (argv[k] == "--regenerate" && sub == "verify") regenerate = true;
        else if (argv[k].rfind("--", 0) == 0) throw UsageError("unknown option '" + argv[k] + "' for 'cache " + sub + "'");
        else files.push_back(argv[k]);
    }
    if (sub == "info") return info(files);
    if (sub == "verify") return verify(files, regenerate);
    if (sub == "merge") return merge(files);
    throw UsageError("unknown subcommand '" + sub + "': expected info, verify or merge");
}

} // namespace patchwork::cli
