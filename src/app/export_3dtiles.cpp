// export --format 3dtiles: the layout `patchwork serve` answers (implicit_tileset.hpp), as
// files, so any static web server can host a baked world. Only the tiles of the chosen levels
// overlapping the region have content; the subtree files say so, and hold their ancestors as
// empty tiles for traversal.
//
// The whole export is written into a sibling directory and renamed into place at the end, so
// the output directory appears complete or not at all (it must not exist yet, or be empty).
#include "app/export_3dtiles.hpp"

#include "tiles3d/gzip.hpp"
#include "tiles3d/implicit_tileset.hpp"
#include "patchwork/region.hpp"
#include "patchwork/tile_cache.hpp"
#include "patchwork/tile_glb.hpp"

#include <unistd.h>

#include <algorithm>
#include <cinttypes>
#include <cstdio>
#include <filesystem>
#include <fstream>

#ifndef PATCHWORK_WEB_DIR
#define PATCHWORK_WEB_DIR ""
#endif

namespace patchwork::cli {

namespace {

namespace fs = std::filesystem;

// Tiles with content, at most: a minute or two of building on this machine's two cores.
constexpr size_t kMaxTilesetTiles = 65536;

void write_file(const fs::path& path, const void* data, size_t size) {
    fs::create_directories(path.parent_path());
    std::ofstream out(path, std::ios::binary | std::ios::trunc);
    out.write(static_cast<const char*>(data), static_cast<std::streamsize>(size));
    out.close();
    if (!out) throw Error("cannot write '" + path.string() + "'");
}

// The file, and with `gzip` its .gz sibling beside it (for a server's gzip_static).
void write_file_and_gz(const fs::path& path, const std::vector<uint8_t>& bytes, bool gzip) {
    write_file(path, bytes.data(), bytes.size());
    if (!gzip) return;
    const std::vector<uint8_t> gz = gzip_compressed(bytes);
    write_file(path.string() + ".gz", gz.data(), gz.size());
}

// Removes the staging directory unless the export got as far as renaming it.
struct Staging {
    fs::path path;
    bool renamed = false;
    ~Staging() {
        std::error_code ec;
        if (!renamed) fs::remove_all(path, ec);
    }
};

} // namespace

int export_3dtiles(const TilesetExport& e, const WorldParams& params) {
    TilesetCoverage coverage;
    coverage.region = e.region;
    coverage.level_min = e.levels.min, coverage.level_max = e.levels.max;
    const int root_level = e.root_level;
    const fs::path& dir = e.dir;
    const int threads = e.threads;
    const Terrain terrain(params);
    const ImplicitTileset tileset(terrain, root_level, coverage, e.delivery);

    const std::vector<ImplicitTile> content = tileset.content_tiles();
    if (content.size() > kMaxTilesetTiles)
        throw Error("region " + to_string(coverage.region) + " at levels " + std::to_string(coverage.level_min) + ":" +
                    std::to_string(coverage.level_max) + " has " + std::to_string(content.size()) +
                    " tiles; a 3dtiles export writes at most " + std::to_string(kMaxTilesetTiles) + " (serve streams any number)");
    std::error_code ec;
    if (fs::exists(fs::symlink_status(dir, ec)) && !(fs::is_directory(dir, ec) && fs::is_empty(dir, ec)))
        throw Error("--out '" + dir.string() + "' exists and is not an empty directory: a 3dtiles export writes a new one");
    const fs::path absolute = fs::absolute(dir);
    if (!absolute.parent_path().empty() && !fs::is_directory(absolute.parent_path(), ec))
        if (!fs::create_directories(absolute.parent_path(), ec) && ec)
            throw Error("cannot create '" + absolute.parent_path().string() + "': " + ec.message());

    Staging staging{absolute.parent_path() / (absolute.filename().string() + ".partial-" + std::to_string(::getpid()))};
    fs::remove_all(staging.path, ec);
    if (!fs::create_directory(staging.path, ec))
        throw Error("cannot create '" + staging.path.string() + "': " + (ec ? ec.message() : "it exists"));

    const std::string json = tileset.tileset_json();
    write_file_and_gz(staging.path / "tileset.json", std::vector<uint8_t>(json.begin(), json.end()), e.gzip);
    const std::vector<ImplicitTile> subtrees = tileset.subtree_roots();
    for (const ImplicitTile& r : subtrees) write_file_and_gz(staging.path / tileset.subtree_path(r), tileset.subtree_file(r), e.gzip);

    // Built in batches, so memory stays bounded whatever the tile count.
    size_t triangles = 0, instances = 0, bytes = 0;
    std::vector<int> per_level(kMaxLevel + 1, 0);
    const size_t batch = 256;
    for (size_t first = 0; first < content.size(); first += batch) {
        const size_t n = std::min(batch, content.size() - first);
        std::vector<TileKey> keys;
        for (size_t k = 0; k < n; ++k) keys.push_back(tileset.world_key(content[first + k]));
        const std::vector<Tile> tiles = build_tiles(params, std::span<const TileKey>(keys), threads);
        for (size_t k = 0; k < n; ++k) {
            TileGlbSummary s;
            const std::vector<uint8_t> glb = tile_glb(tiles[k], tileset.content_options(keys[k].level), &s);
            write_file(staging.path / tileset.content_path(content[first + k], e.delivery.compression), glb.data(), glb.size());
            triangles += s.triangles, instances += s.instances, bytes += glb.size();
            ++per_level[static_cast<size_t>(keys[k].level)];
        }
    }

    // The web viewer, so `python3 -m http.server -d DIR` is a complete site.
    size_t viewer_files = 0;
    const std::string web = PATCHWORK_WEB_DIR;
    if (e.viewer && !web.empty() && fs::is_directory(web, ec)) {
        fs::copy(web, staging.path, fs::copy_options::recursive, ec);
        if (ec) throw Error("cannot copy the web viewer from '" + web + "': " + ec.message());
        for (auto it = fs::recursive_directory_iterator(web, ec); !ec && it != fs::recursive_directory_iterator(); it.increment(ec))
            viewer_files += it->is_regular_file(ec);
    }

    if (fs::exists(absolute, ec)) fs::remove(absolute, ec);  // the empty directory
    fs::rename(staging.path, absolute, ec);
    if (ec) throw Error("cannot rename '" + staging.path.string() + "' to '" + absolute.string() + "': " + ec.message());
    staging.renamed = true;

    std::printf("exported %zu tiles (%zu triangles, %zu instances, %.1f MB of glTF) of world %016" PRIx64
                " as a 3D Tiles 1.1 tileset (root level %d)\n",
                content.size(), triangles, instances, static_cast<double>(bytes) / 1e6, params_hash(params), root_level);
    for (int level = coverage.level_max; level >= coverage.level_min; --level)
        std::printf("  level %d: %d tiles\n", level, per_level[static_cast<size_t>(level)]);
    std::printf("wrote tileset.json, %zu subtrees, %zu tiles%s to %s\n", subtrees.size(), content.size(),
                viewer_files ? (" and the web viewer (" + std::to_string(viewer_files) + " files)").c_str() : "", absolute.string().c_str());
    return 0;
}

} // namespace patchwork::cli
