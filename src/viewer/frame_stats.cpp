#include "viewer/frame_stats.hpp"

#include "cli/json_output.hpp"
#include "cli/run_stats.hpp"
#include "patchwork/atomic_file.hpp"

#include <glm/geometric.hpp>

#include <algorithm>
#include <cmath>

namespace patchwork::viewer {

void FrameStats::add_streaming(const FrameTimes& t, const DrawnCut& drawn, const StreamerStats& st, size_t resident, bool complete,
                               const glm::dvec3& eye, double tile_size_m, double seconds) {
    upload_ms_.push_back(t.tiles_ms + t.stitched_ms + t.clouds_ms);
    upload_parts_ms_[0].push_back(t.tiles_ms);
    upload_parts_ms_[1].push_back(t.stitched_ms);
    upload_parts_ms_[2].push_back(t.clouds_ms);
    lod_ms_.push_back(t.lod_ms);
    peak_resident_ = std::max(peak_resident_, resident);
    if (upload_ms_.size() > 1) max_backlog_ = std::max(max_backlog_, st.in_flight + st.ready);
    if (full_view_s_ < 0 && complete) full_view_s_ = seconds, full_view_frame_ = upload_ms_.size();
    tiles_per_level_.clear();
    view_distance_drawn_ = 0.0;
    for (const TileKey& k : drawn.tiles) {
        ++tiles_per_level_[k.level];
        // The farthest point of the tile's square from the camera, in x and z.
        const double s = tile_size_m * static_cast<double>(k.span());
        const double fx = std::max(std::abs(static_cast<double>(k.x) * s - eye.x), std::abs(static_cast<double>(k.x + 1) * s - eye.x));
        const double fz = std::max(std::abs(static_cast<double>(k.z) * s - eye.z), std::abs(static_cast<double>(k.z + 1) * s - eye.z));
        view_distance_drawn_ = std::max(view_distance_drawn_, std::hypot(fx, fz));
    }
    max_tiles_drawn_ = std::max(max_tiles_drawn_, drawn.tiles.size());
    // Drawn neighbours more than a level apart can crack (a parent standing in next to a finer
    // tile); the selection itself is balanced, so this counts stand-ins only.
    max_cracks_ = std::max(max_cracks_, drawn.cracks);
}

void FrameStats::add_move(const glm::dvec3& before, const glm::dvec3& after) {
    distance_ += glm::length(glm::dvec2(after.x - before.x, after.z - before.z));
}

void FrameStats::add_memory_sample(double seconds, size_t buffer_bytes, size_t tile_bytes, size_t resident) {
    constexpr double mib = 1.0 / (1 << 20);
    memory_.push_back({seconds, cli::rss_mib(), static_cast<double>(buffer_bytes) * mib, static_cast<double>(tile_bytes) * mib, resident});
}

std::pair<double, double> FrameStats::recent_frame_ms(size_t frames) const {
    const size_t n = std::min(frame_ms_.size(), frames);
    const std::vector<double> recent(frame_ms_.end() - static_cast<std::ptrdiff_t>(n), frame_ms_.end());
    return {cli::percentile(recent, 0.5), cli::percentile(recent, 0.99)};
}

void FrameStats::write_json(const std::string& path, const StreamerStats& st, double seconds) const {
    using cli::percentile;
    // From the frame the whole view was first there on (-1: never).
    const auto flying = [&](const std::vector<double>& v, double q) {
        return full_view_frame_ < v.size() ? percentile(std::vector<double>(v.begin() + static_cast<std::ptrdiff_t>(full_view_frame_), v.end()), q)
                                           : -1.0;
    };
    cli::JsonObject j;
    j["frames"] = frame_ms_.size();
    j["frame_ms_median"] = percentile(frame_ms_, 0.5), j["frame_ms_p99"] = percentile(frame_ms_, 0.99);
    j["upload_ms_p99"] = percentile(upload_ms_, 0.99), j["upload_ms_p99_flying"] = flying(upload_ms_, 0.99);
    j["frame_ms_median_flying"] = flying(frame_ms_, 0.5), j["frame_ms_p99_flying"] = flying(frame_ms_, 0.99);
    j["upload_tiles_ms_p99"] = percentile(upload_parts_ms_[0], 0.99);
    j["upload_stitched_ms_p99"] = percentile(upload_parts_ms_[1], 0.99);
    j["upload_clouds_ms_p99"] = percentile(upload_parts_ms_[2], 0.99);
    j["lod_ms_median"] = percentile(lod_ms_, 0.5), j["lod_ms_p99"] = percentile(lod_ms_, 0.99);
    j["tiles_generated"] = st.generated, j["tiles_dropped"] = st.dropped;
    j["tiles_from_cache"] = st.from_cache, j["tiles_cancelled"] = st.cancelled;
    j["peak_tiles_resident"] = peak_resident_, j["peak_rss_mb"] = cli::peak_rss_mb();
    j["distance_m"] = distance_, j["seconds"] = seconds;
    j["time_to_full_view_s"] = full_view_s_, j["max_backlog_tiles"] = max_backlog_;
    j["view_distance_m"] = view_distance_drawn_, j["triangles_drawn"] = max_triangles_drawn_;
    j["tiles_drawn"] = max_tiles_drawn_, j["seam_cracks_max"] = max_cracks_;
    j["tiles_failed"] = st.failed;
    cli::JsonObject per_level = cli::JsonObject::object();
    for (const auto& [level, count] : tiles_per_level_) per_level[std::to_string(level)] = count;
    j["tiles_per_level"] = per_level;
    cli::JsonObject samples = cli::JsonObject::array();
    for (const MemorySample& m : memory_)
        samples.push_back({{"s", m.seconds}, {"rss_mib", m.rss_mib}, {"buffer_mib", m.buffer_mib}, {"tile_mib", m.tile_mib}, {"resident", m.resident}});
    j["memory_samples"] = samples;
    j["start"] = {start_eye_.x, start_eye_.z};
    AtomicFile out(path);
    out.stream() << cli::json_text(j) << "\n";
    out.finish();
    out.commit();
}

} // namespace patchwork::viewer
