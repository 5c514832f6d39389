// export --verify DIR: a static 3D Tiles export checked against its record and manifests.
// Every file the record's plan calls for must be present, listed in a manifest, and hold the
// bytes the manifest names; files no one wrote (a killed run's temporaries, strays) are named
// too. With --regenerate, a sample of the tiles (or all) is built again and compared.
#include "app/export_3dtiles.hpp"

#include "app/export_manifest.hpp"
#include "app/export_record.hpp"

#include "patchwork/build_tile.hpp"
#include "patchwork/error.hpp"
#include "patchwork/hash.hpp"
#include "patchwork/tile_glb.hpp"

#include <tbb/parallel_pipeline.h>
#include <tbb/task_arena.h>

#include <algorithm>
#include <cinttypes>
#include <cstdio>
#include <cstring>
#include <set>

namespace patchwork::cli {

namespace {

namespace fs = std::filesystem;

constexpr size_t kNamedProblems = 20;  // listed one by one; the rest counted

bool same_bytes(const std::string& a, const std::vector<uint8_t>& b) {
    return a.size() == b.size() && std::memcmp(a.data(), b.data(), a.size()) == 0;
}

struct Problems {
    uint64_t good = 0, missing = 0, unlisted = 0, wrong = 0, stray = 0, regenerated = 0, regenerated_wrong = 0;
    std::vector<std::string> named;
    std::set<uint64_t> unlisted_paths;  // expected files that are there but unlisted: not strays
    void add(uint64_t& counter, std::string what) {
        ++counter;
        if (named.size() < kNamedProblems) named.push_back(std::move(what));
    }
    uint64_t total() const { return missing + unlisted + wrong + stray + regenerated_wrong; }
};

// The shard count of the manifests, for naming a file's owner ("shard 2/4"); 0 when they use
// several numberings or there are none.
uint32_t shard_count(const std::vector<ShardState>& shards) {
    std::set<uint32_t> counts;
    for (const ShardState& s : shards) counts.insert(s.shard.n);
    return counts.size() == 1 ? *counts.begin() : 0;
}

std::string owner_text(uint32_t k, uint32_t n) { return n ? " (shard " + std::to_string(k) + "/" + std::to_string(n) + ")" : std::string(); }

// One file checked against the manifests: read, hashed, compared.
struct FileCheck {
    std::string path;
    std::string owner;
    int verdict = 0;  // 0 good, 1 missing, 2 unlisted, 3 wrong
    std::string why;
};

FileCheck check_file(const fs::path& dir, const ManifestIndex& index, std::string path, std::string owner) {
    FileCheck c;
    c.path = std::move(path), c.owner = std::move(owner);
    const ManifestIndex::Entry* e = index.find(c.path);
    const std::optional<std::string> bytes = read_whole_file(dir / c.path);
    if (!bytes) {
        c.verdict = 1;
        return c;
    }
    if (!e) {
        c.verdict = 2;
        return c;
    }
    const uint64_t h = hash_bytes(bytes->data(), bytes->size());
    if (e->conflict) c.verdict = 3, c.why = "the manifests list it with two contents";
    else if (bytes->size() != e->size || h != e->hash)
        c.verdict = 3, c.why = std::to_string(bytes->size()) + " bytes hashing " + hash_hex(h) + ", the manifest says " +
                               std::to_string(e->size) + " bytes hashing " + hash_hex(e->hash);
    return c;
}

void tally(Problems& p, const FileCheck& c) {
    switch (c.verdict) {
    case 0: ++p.good; break;
    case 1: p.add(p.missing, "missing: " + c.path + c.owner); break;
    case 2:
        p.unlisted_paths.insert(ManifestIndex::path_hash(c.path));
        p.add(p.unlisted, "not in any manifest (its run was stopped before listing it; run it again): " + c.path + c.owner); break;
    default: p.add(p.wrong, "wrong: " + c.path + c.owner + ": " + c.why); break;
    }
}

} // namespace

int verify_3dtiles(const TilesetVerify& v) {
    const fs::path dir = fs::absolute(v.dir);
    const fs::path record_path = dir / "manifests" / "export.json";
    std::error_code ec;
    if (!fs::is_directory(dir, ec)) throw Error("--verify '" + v.dir.string() + "': no such directory");
    if (!fs::exists(record_path, ec))
        throw Error("--verify '" + v.dir.string() + "' holds no export record (manifests/export.json): not a 3dtiles export");
    const ExportRecord record = ExportRecord::read(record_path);
    const WorldParams params = parse_world_toml(record.world_toml, record_path.string() + " (world)");
    if (params_hash(params) != record.world_hash)
        throw Error(record_path.string() + ": the world's parameters hash to " + hash_hex(params_hash(params)) + ", not the " +
                    hash_hex(record.world_hash) + " it records");
    std::optional<TileCompression> compression;
    for (const TileCompression c : {TileCompression::Meshopt, TileCompression::None})
        if (encoding_name(c) == record.encoding) compression = c;
    if (record.generator != kGeneratorVersion || !compression)
        throw Error(record_path.string() + ": made by another version of Patchwork (generator " + std::to_string(record.generator) +
                    ", encoding " + record.encoding + "; this one has generator " + std::to_string(kGeneratorVersion) + ", encoding " +
                    encoding_name(TileCompression::Meshopt) + ")");
    ExportScope scope;
    scope.region = record.region, scope.levels = record.levels, scope.root_level = record.root_level;
    scope.delivery.compression = *compression, scope.delivery.georeference = record.georeference;
    scope.gzip = record.gzip, scope.viewer = false;
    const ExportPlan plan(params, scope);
    const ImplicitTileset& tileset = plan.tileset();
    const ManifestIndex index = ManifestIndex::read(dir);
    const uint32_t shards = shard_count(index.shards());
    Problems p;

    // The shared files, against the record.
    std::set<std::string> shared;
    for (const RecordedFile& f : record.shared) {
        shared.insert(f.path);
        const std::optional<std::string> bytes = read_whole_file(dir / f.path);
        if (!bytes) p.add(p.missing, "missing: " + f.path);
        else if (bytes->size() != f.size || hash_bytes(bytes->data(), bytes->size()) != f.hash)
            p.add(p.wrong, "wrong: " + f.path + ": not the bytes the record names");
        else ++p.good;
    }
    // tileset.json follows from the record: it must be this plan's.
    if (const std::optional<std::string> t = read_whole_file(dir / "tileset.json"); t && !same_bytes(*t, plan.shared_files().front().bytes))
        p.add(p.wrong, "wrong: tileset.json is not the tileset of the record's world, region and levels");

    // The subtrees and their .gz.
    const std::vector<ImplicitTile>& roots = plan.subtree_roots();
    for (size_t i = 0; i < roots.size(); ++i) {
        const std::string owner = owner_text(ExportPlan::subtree_owner(i, shards), shards);
        const std::string path = tileset.subtree_path(roots[i]);
        tally(p, check_file(dir, index, path, owner));
        if (record.gzip) tally(p, check_file(dir, index, path + ".gz", owner));
    }

    // The tiles, read and hashed on the workers; with --regenerate every k-th also rebuilt.
    // Exactly min(N, tiles) of them, evenly spread: position p when p·N mod tiles < N.
    const uint64_t total = plan.tile_count(), sample = std::min(v.regenerate, total);
    const auto rebuild = [&](uint64_t p) { return sample && static_cast<uint64_t>((static_cast<unsigned __int128>(p) * sample) % total) < sample; };
    struct TileCheck {
        TileKey key;
        uint64_t position = 0;
        FileCheck file;
        int rebuilt = -1;  // -1 not rebuilt, 0 same, 1 differs
    };
    ExportPlan::TileCursor cursor(plan);
    uint64_t position = 0;
    const auto next_tile = [&](tbb::flow_control& fc) {
        TileCheck t;
        if (!cursor.next(t.key)) fc.stop();
        t.position = position++;
        return t;
    };
    const auto check_tile = [&](TileCheck t) {
        const std::string owner = owner_text(ExportPlan::tile_owner(t.key, shards), shards);
        t.file = check_file(dir, index, plan.tile_path(t.key), owner);
        const std::optional<std::string> on_disk = rebuild(t.position) ? read_whole_file(dir / t.file.path) : std::nullopt;
        if (on_disk) {  // (a missing file is reported as such)
            BuildContext ctx;
            const std::vector<uint8_t> glb = tile_glb(build_tile(plan.terrain(), t.key, ctx), tileset.content_options(t.key.level));
            t.rebuilt = same_bytes(*on_disk, glb) ? 0 : 1;
        }
        return t;
    };
    const auto count_tile = [&](const TileCheck& t) {
        tally(p, t.file);
        if (t.rebuilt < 0) return;
        ++p.regenerated;
        if (t.rebuilt) p.add(p.regenerated_wrong, "built again, differs: " + t.file.path + " (" + describe(t.key) + ")");
    };
    tbb::task_arena arena(v.threads > 0 ? v.threads : tbb::task_arena::automatic);
    arena.execute([&] {
        tbb::parallel_pipeline(4 * static_cast<size_t>(arena.max_concurrency()),
                               tbb::make_filter<void, TileCheck>(tbb::filter_mode::serial_in_order, next_tile) &
                                   tbb::make_filter<TileCheck, TileCheck>(tbb::filter_mode::parallel, check_tile) &
                                   tbb::make_filter<TileCheck, void>(tbb::filter_mode::serial_in_order, count_tile));
    });

    // Files no plan calls for: a killed run's temporaries, or strays.
    for (auto it = fs::recursive_directory_iterator(dir, ec); !ec && it != fs::recursive_directory_iterator(); it.increment(ec)) {
        const std::string rel = fs::relative(it->path(), dir).generic_string();
        if (rel == "manifests" && it->is_directory()) {
            it.disable_recursion_pending();
            continue;
        }
        if (!it->is_regular_file(ec) || shared.count(rel) || index.find(rel) || p.unlisted_paths.count(ManifestIndex::path_hash(rel)))
            continue;
        p.add(p.stray, "stray (no manifest or record lists it): " + rel);
    }
    if (ec) throw Error("cannot list '" + dir.string() + "': " + ec.message());

    std::printf("%s: 3dtiles export of world %016" PRIx64 " (generator %u, %s), region %s, levels %d:%d, root level %d\n",
                dir.string().c_str(), record.world_hash, record.generator, record.encoding.c_str(), to_string(record.region).c_str(),
                record.levels.min, record.levels.max, record.root_level);
    for (const ShardState& s : index.shards())
        std::printf("  shard %u/%u: %" PRIu64 " files listed, %s\n", s.shard.k, s.shard.n, s.files, s.complete ? "complete" : "not complete");
    for (const std::string& line : p.named) std::printf("  %s\n", line.c_str());
    if (p.total() > p.named.size()) std::printf("  ... and %" PRIu64 " more\n", p.total() - p.named.size());
    std::printf("%" PRIu64 " files good; %" PRIu64 " missing, %" PRIu64 " not in a manifest, %" PRIu64 " wrong, %" PRIu64 " stray",
                p.good, p.missing, p.unlisted, p.wrong, p.stray);
    if (p.regenerated) std::printf("; %" PRIu64 " tiles built again, %" PRIu64 " differ", p.regenerated, p.regenerated_wrong);
    std::printf("\n");
    return p.total() ? 1 : 0;
}

} // namespace patchwork::cli
