#include "viewer/viewer_world.hpp"

#include "lod/lod_world.hpp"
#include "patchwork/cached_tile.hpp"
#include "patchwork/tile_cache.hpp"

#include <glm/geometric.hpp>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <mutex>
#include <set>

namespace patchwork::viewer {

namespace {

using Clock = std::chrono::steady_clock;

double ms_since(Clock::time_point t) { return std::chrono::duration<double, std::milli>(Clock::now() - t).count(); }

} // namespace

// The baked cache the viewer reads (--cache), shared by the workers: one connection, guarded.
struct ViewerWorld::SharedCache {
    std::mutex lock;
    std::unique_ptr<TileCache> cache;
};

ViewerWorld::ViewerWorld(const WorldParams& params, const std::optional<std::string>& cache) : cache_(std::make_shared<SharedCache>()) {
    if (cache) cache_->cache = std::make_unique<TileCache>(*cache, params, TileCache::Mode::ReadOnly);
    start(params);
}

// The streamer first (it waits for its builds), then the stitcher (its jobs hold tiles).
ViewerWorld::~ViewerWorld() {
    streamer_.reset();
    stitcher_.reset();
}

void ViewerWorld::start(const WorldParams& params) {
    params_ = params;
    terrain_ = std::make_shared<const Terrain>(params_);
    lod_ = lod_world(*terrain_);
    sky_ = std::make_unique<CloudSky>(params_, kCloudDistance, kCloudNear);
    sky_fresh_ = false;
    cut_.reset();
    drawn_ = {};
    uploaded_.clear();
    cut_complete_ = false;
    // The viewer streams the level-of-detail cut (update with an explicit list), so the radius
    // options of StreamerOptions do not apply.
    StreamerOptions o;
    o.tile_size_m = params_.tile.size_m;
    o.max_in_flight = 24;  // a far view is ~100-170 tiles: keep every worker busy between frames
    o.lru_tiles = 256;
    streamer_ = std::make_unique<Streamer>(o, [terrain = terrain_, cache = cache_](TileKey c) {
        // Read on the worker thread; a missing tile is built, a corrupt one reported and rebuilt.
        std::optional<std::vector<uint8_t>> row;
        if (cache->cache) {
            std::lock_guard<std::mutex> guard(cache->lock);
            row = cache->cache->get(c);
        }
        Tile tile = load_or_build(row, *terrain, c, [](const std::string& m) { std::fprintf(stderr, "patchwork-viewer: %s\n", m.c_str()); });
        return std::make_shared<const ViewerTile>(pack_viewer_tile(std::move(tile)));
    });
    // Stitching runs on the workers too: the main thread only sends the packed result.
    stitcher_ = std::make_unique<StitchScheduler>(params_, [](TileMesh&& stitched) -> std::shared_ptr<const void> {
        return std::make_shared<const std::vector<PackedVertex>>(pack_flat_vertices(stitched));
    });
}

void ViewerWorld::regenerate(const WorldParams& params, render::Renderer& renderer) {
    streamer_.reset();  // waits for its workers
    stitcher_.reset();  // and for the stitch jobs, which read the tiles
    renderer.clear();
    // A baked cache belongs to the world it was made for.
    if (cache_->cache && cache_->cache->world_hash() != params_hash(params)) cache_->cache.reset();
    start(params);
}

// The wanted cut and what to request: the cut, then (once the last frame's cut was all there)
// its parents, stand-ins for tiles still being built and what drawn_tiles rebalances a
// stand-in's neighbours with. After a start or a jump the cut itself comes first.
std::vector<TileKey> ViewerWorld::select(const FrameRequest& r) {
    LodView lv;
    lv.camera = r.camera.eye;
    lv.direction = glm::dvec3(r.camera.forward());
    lv.fov_y_deg = render::View{}.fov_deg;  // the renderer's field of view
    lv.viewport_height_px = std::max(r.height, 1);
    lv.aspect = static_cast<double>(std::max(r.width, 1)) / std::max(r.height, 1);
    lv.pixel_error = r.pixel_error;
    lv.view_distance_m = r.view_distance_m;
    lv.full_detail_m = kObjectDistance;
    cut_ = select_lod(lv, lod_, cut_ ? &*cut_ : nullptr);
    std::vector<TileKey> requests = cut_->keys();
    if (cut_complete_) {
        std::set<TileKey> parents;
        const size_t n = requests.size();
        for (size_t k = 0; k < n; ++k)
            if (requests[k].level < kMaxLevel && parents.insert(requests[k].parent()).second) requests.push_back(requests[k].parent());
    }
    return requests;
}

size_t ViewerWorld::uploaded_tile_bytes() const {
    size_t bytes = 0;
    for (const auto& [key, tile] : uploaded_) bytes += tile->held_bytes();
    return bytes;
}

// Finished tiles within the frame's budget. The budget is checked before each tile, so one tile
// larger than it still goes. Past upload_budget_ms of GL work the frame's uploads stop (the first
// tile always goes, so loading never stalls). While part of the view has nothing to show at all
// (the start, a jump) there is nothing to keep smooth: four times the bytes and no time limit.
size_t ViewerWorld::upload_tiles(const FrameRequest& r, render::Renderer& renderer) {
    const bool filling = drawn_.holes > 0 || drawn_.tiles.empty();
    const size_t budget = filling ? 4 * r.upload_budget_bytes : r.upload_budget_bytes;
    const double time_budget_ms = filling ? 1e9 : r.upload_budget_ms;
    const auto start = Clock::now();
    size_t sent = 0;
    Streamer::Finished f;
    while (sent < budget && (sent == 0 || ms_since(start) < time_budget_ms) && streamer_->pop_finished(f)) {
        sent += renderer.upload(*f.payload);
        uploaded_[f.key] = f.payload;
        stitcher_->forget(f.key);
    }
    return sent;
}

// Stitched terrain shares the frame's upload budget, and half its time; what does not fit waits.
void ViewerWorld::upload_stitched(const FrameRequest& r, size_t sent, render::Renderer& renderer) {
    const auto start = Clock::now();
    StitchedTerrain s;
    while (sent < r.upload_budget_bytes && ms_since(start) < 0.5 * r.upload_budget_ms && stitcher_->pop(s)) {
        if (!s.error.empty()) {
            std::fprintf(stderr, "patchwork-viewer: stitching %s: %s\n", describe(s.key).c_str(), s.error.c_str());
            continue;
        }
        if (!renderer.has(s.key)) continue;
        sent += renderer.replace_terrain(s.key, *std::static_pointer_cast<const std::vector<PackedVertex>>(s.prepared));
        stitcher_->accept(s);
    }
}

// The sky's clouds in the view cone (half the diagonal field of view, plus a margin), refreshed
// when the camera has moved or turned enough to matter (the cone has a margin), not every frame:
// the instance upload is a millisecond on llvmpipe.
void ViewerWorld::update_sky(const FrameRequest& r, render::Renderer& renderer) {
    const glm::dvec3 dir = glm::normalize(glm::dvec3(r.camera.forward()));
    const double aspect = static_cast<double>(std::max(r.width, 1)) / std::max(r.height, 1);
    const double half_v = 0.5 * render::View{}.fov_deg * 3.14159265358979 / 180.0;
    const double half_diag = std::atan(std::tan(half_v) * std::sqrt(1.0 + aspect * aspect)) + 0.1;
    const bool moved = glm::length(r.camera.eye - sky_eye_) > 20.0 || glm::dot(dir, sky_dir_) < 0.9995 || !sky_fresh_;
    if (!moved) return;
    sky_->update(r.camera.eye, dir, std::cos(std::min(half_diag, 3.0)));
    sky_eye_ = r.camera.eye, sky_dir_ = dir, sky_fresh_ = true;
    renderer.set_sky_clouds(sky_->near(), sky_->far());
}

FrameTimes ViewerWorld::update(const FrameRequest& r, render::Renderer& renderer) {
    FrameTimes t;
    const auto lod0 = Clock::now();
    streamer_->update(select(r), drawn_.tiles);
    // Reproducible runs (tests): let the workers finish each frame's requests first, so what is
    // loaded depends on the path only, not on how fast this machine is.
    if (r.wait_for_tiles) streamer_->wait_idle();
    for (TileKey c : streamer_->take_dropped()) renderer.drop(c), uploaded_.erase(c), stitcher_->forget(c);
    t.lod_ms = ms_since(lod0);

    const auto up0 = Clock::now();
    const size_t sent = upload_tiles(r, renderer);
    t.tiles_ms = ms_since(up0);

    const auto lod1 = Clock::now();
    drawn_ = drawn_tiles(*cut_, [&](const TileKey& k) { return uploaded_.count(k) > 0; });
    stitcher_->update(drawn_.tiles, [&](const TileKey& k) {
        const std::shared_ptr<const ViewerTile>& v = uploaded_.at(k);
        return std::shared_ptr<const Tile>(v, &v->tile);
    });
    if (r.wait_for_tiles) stitcher_->wait();
    t.lod_ms += ms_since(lod1);

    const auto st0 = Clock::now();
    upload_stitched(r, sent, renderer);
    t.stitched_ms = ms_since(st0);
    const auto sky0 = Clock::now();
    update_sky(r, renderer);
    t.clouds_ms = ms_since(sky0);

    const std::vector<TileKey> wanted = cut_->keys();
    cut_complete_ = !wanted.empty() && std::all_of(wanted.begin(), wanted.end(), [&](const TileKey& k) { return uploaded_.count(k) > 0; });
    return t;
}

std::optional<std::string> ViewerWorld::new_failure() {
    const StreamerStats st = streamer_->stats();
    if (st.failed <= failures_reported_) return std::nullopt;
    failures_reported_ = st.failed;
    return streamer_->last_error();
}

} // namespace patchwork::viewer
