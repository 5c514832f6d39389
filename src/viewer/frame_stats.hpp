// The viewer's figures over a run, gathered frame by frame and written as one JSON object
// (--stats-json): frame, upload and level-of-detail times and their percentiles (also over the
// flight after the first full view, the *_flying keys), tiles built, dropped, resident and drawn
// per level, how far the drawn world reaches, the distance flown and the peak memory.
#pragma once

#include "lod/lod_selection.hpp"
#include "lod/tile_streamer.hpp"
#include "viewer/viewer_world.hpp"

#include <glm/vec3.hpp>

#include <cstddef>
#include <map>
#include <string>
#include <vector>

namespace patchwork::viewer {

class FrameStats {
public:
    explicit FrameStats(const glm::dvec3& start_eye) : start_eye_(start_eye) {}

    /// After a frame's streaming: its times and what is drawn. `complete`: every tile of the cut
    /// is uploaded (the first such frame starts the flight's figures). `seconds`: since the start.
    void add_streaming(const FrameTimes& t, const DrawnCut& drawn, const StreamerStats& st, size_t resident, bool complete,
                       const glm::dvec3& eye, double tile_size_m, double seconds);
    /// The camera moved from `before` to `after` (distance over the ground).
    void add_move(const glm::dvec3& before, const glm::dvec3& after);
    /// After drawing: the terrain triangles drawn.
    void add_drawn_triangles(size_t triangles) { max_triangles_drawn_ = std::max(max_triangles_drawn_, triangles); }
    /// The frame's whole time, milliseconds.
    void add_frame_ms(double ms) { frame_ms_.push_back(ms); }
    /// Where memory stands at `seconds` since the start: the process's resident memory (read
    /// here), the renderer's buffer bytes, the uploaded tiles' heap bytes and their count.
    /// Taken every kMemorySampleSeconds; written as the memory_samples array.
    void add_memory_sample(double seconds, size_t buffer_bytes, size_t tile_bytes, size_t resident);
    static constexpr double kMemorySampleSeconds = 10.0;

    const std::map<int, size_t>& tiles_per_level() const { return tiles_per_level_; }
    /// Median and p99 frame times of the last `frames` frames, milliseconds.
    std::pair<double, double> recent_frame_ms(size_t frames) const;

    /// Writes the JSON object to `path` (a temporary name, then renamed); throws patchwork::Error
    /// naming the file when it cannot.
    void write_json(const std::string& path, const StreamerStats& st, double seconds) const;

private:
    glm::dvec3 start_eye_;
    std::vector<double> frame_ms_, upload_ms_, lod_ms_;
    std::vector<double> upload_parts_ms_[3];  // new tiles, stitched terrain, sky clouds
    size_t peak_resident_ = 0, max_backlog_ = 0, max_triangles_drawn_ = 0, max_tiles_drawn_ = 0, max_cracks_ = 0;
    double full_view_s_ = -1.0;   // when the first view was fully loaded (-1: never)
    size_t full_view_frame_ = 0;  // and at which frame: the flight's figures start there
    double view_distance_drawn_ = 0.0, distance_ = 0.0;
    std::map<int, size_t> tiles_per_level_;  // of the last frame
    struct MemorySample {
        double seconds, rss_mib, buffer_mib, tile_mib;
        size_t resident;
    };
    std::vector<MemorySample> memory_;
};

} // namespace patchwork::viewer
