#include "app/export_plan.hpp"

#include "tiles3d/gzip.hpp"
#include "patchwork/bake_request.hpp"
#include "patchwork/error.hpp"
#include "patchwork/hash.hpp"

#include <algorithm>

#ifndef PATCHWORK_WEB_DIR
#define PATCHWORK_WEB_DIR ""
#endif

namespace patchwork::cli {

namespace fs = std::filesystem;

ExportPlan::ExportPlan(const WorldParams& params, const ExportScope& scope)
    : params_(params), scope_(scope), terrain_(std::make_unique<Terrain>(params_)) {
    TilesetCoverage coverage;
    coverage.region = scope.region;
    coverage.level_min = scope.levels.min, coverage.level_max = scope.levels.max;
    tileset_ = std::make_unique<ImplicitTileset>(*terrain_, scope.root_level, coverage, scope.delivery);
    for (int level = scope.levels.min; level <= scope.levels.max; ++level) tile_count_ += level_region(scope.region, level).tile_count();
    subtree_roots_ = tileset_->subtree_roots();

    const std::string json = tileset_->tileset_json();
    shared_.push_back({"tileset.json", std::vector<uint8_t>(json.begin(), json.end())});
    if (scope.gzip) shared_.push_back({"tileset.json.gz", gzip_compressed(shared_.back().bytes)});
    // The web viewer, so that any static file server of the directory is a complete site.
    const fs::path web = PATCHWORK_WEB_DIR;
    std::error_code ec;
    if (scope.viewer && !web.empty() && fs::is_directory(web, ec)) {
        for (auto it = fs::recursive_directory_iterator(web, ec); !ec && it != fs::recursive_directory_iterator(); it.increment(ec)) {
            if (!it->is_regular_file(ec)) continue;
            const std::optional<std::string> bytes = read_whole_file(it->path());
            if (!bytes) throw Error("cannot read the web viewer's '" + it->path().string() + "'");
            shared_.push_back({fs::relative(it->path(), web).generic_string(), std::vector<uint8_t>(bytes->begin(), bytes->end())});
        }
        if (ec) throw Error("cannot read the web viewer from '" + web.string() + "': " + ec.message());
    }
    std::sort(shared_.begin(), shared_.end(), [](const SharedFile& a, const SharedFile& b) { return a.path < b.path; });
}

std::string ExportPlan::tile_path(TileKey key) const {
    return tileset_->content_path(tileset_->implicit_tile(key), scope_.delivery.compression);
}

uint32_t ExportPlan::tile_owner(TileKey key, uint32_t n) { return shard_of(key, n); }

ExportRecord ExportPlan::record() const {
    ExportRecord r;
    r.world_toml = to_canonical_toml(params_);
    r.world_hash = params_hash(params_);
    r.generator = kGeneratorVersion;
    r.root_level = scope_.root_level;
    r.region = scope_.region;
    r.levels = scope_.levels;
    r.encoding = encoding_name(scope_.delivery.compression);
    r.georeference = scope_.delivery.georeference;
    r.gzip = scope_.gzip;
    for (const SharedFile& f : shared_) r.shared.push_back({f.path, hash_bytes(f.bytes.data(), f.bytes.size()), f.bytes.size()});
    return r;
}

ExportPlan::TileCursor::TileCursor(const ExportPlan& plan) : plan_(plan), level_(plan.scope_.levels.max) {
    rect_ = level_region(plan.scope_.region, level_);
    x_ = rect_.x0, z_ = rect_.z0;
}

bool ExportPlan::TileCursor::next(TileKey& key) {
    if (level_ < plan_.scope_.levels.min) return false;
    key = TileKey(level_, x_, z_);
    if (++x_ > rect_.x1) {
        x_ = rect_.x0;
        if (++z_ > rect_.z1) {
            if (--level_ >= plan_.scope_.levels.min) {
                rect_ = level_region(plan_.scope_.region, level_);
                x_ = rect_.x0, z_ = rect_.z0;
            }
        }
    }
    return true;
}

} // namespace patchwork::cli
