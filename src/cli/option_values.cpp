#include "cli/option_values.hpp"

#include "patchwork/tile_coord.hpp"

#include <algorithm>
#include <charconv>
#include <cstdlib>
#include <cstring>
#include <cmath>
#include <cstdio>
#include <filesystem>

namespace patchwork::cli {

glm::dvec3 parse_vec3(const std::string& option, const std::string& text) {
    glm::dvec3 v;
    const char* p = text.data();
    const char* end = text.data() + text.size();
    for (int k = 0; k < 3; ++k) {
        const auto r = std::from_chars(p, end, v[k]);
        if (r.ec != std::errc() || !std::isfinite(v[k])) throw UsageError("--" + option + " " + text + ": expected X,Y,Z in metres");
        v[k] += 0.0;  // −0 is 0
        p = r.ptr;
        if (k < 2) {
            if (p == end || *p != ',') throw UsageError("--" + option + " " + text + ": expected X,Y,Z in metres");
            ++p;
        }
    }
    if (p != end) throw UsageError("--" + option + " " + text + ": expected X,Y,Z in metres");
    return v;
}

void check_in_world(const std::string& option, const glm::dvec3& p, double tile_size_m) {
    const double limit = 1125899906842624.0 * tile_size_m;  // 2^50 tiles
    if (!(std::abs(p.x) <= limit && std::abs(p.z) <= limit))
        throw UsageError("--" + option + ": x and z must lie within ±2^50 tiles (±" + format_number(limit) + " m) of the origin");
}

TileRegion parse_region_option(const std::string& option, const std::string& text) {
    try {
        return parse_region(text);
    } catch (const Error& e) {
        throw UsageError("--" + option + ": " + e.what());
    }
}

void check_output_file(const std::string& option, const std::string& path) {
    std::error_code ec;
    const std::filesystem::path target(path);
    if (path.empty()) throw UsageError("--" + option + ": expected a file name");
    if (std::filesystem::is_directory(target, ec)) throw UsageError("--" + option + " " + path + ": is a directory");
    const std::filesystem::path parent = target.parent_path();
    if (!parent.empty() && !std::filesystem::is_directory(parent, ec))
        throw UsageError("--" + option + " " + path + ": no directory '" + parent.string() + "'");
}

glm::ivec2 parse_size(const std::string& s) {
    const size_t x = s.find('x');
    int w = 0, h = 0;
    const auto a = std::from_chars(s.data(), s.data() + (x == std::string::npos ? 0 : x), w);
    const auto b = x == std::string::npos ? a : std::from_chars(s.data() + x + 1, s.data() + s.size(), h);
    if (x == std::string::npos || a.ec != std::errc() || b.ec != std::errc() || b.ptr != s.data() + s.size() || w < 8 || h < 8 ||
        w > 8192 || h > 8192)
        throw UsageError("--size " + s + ": expected WxH, each 8 .. 8192, e.g. --size 1920x1080");
    return {w, h};
}

glm::dvec3 parse_scale(const std::string& option, const std::string& text, double max) {
    const auto bad = [&] {
        return UsageError("--" + option + " " + text + ": expected three numbers X,Y,Z in (0, " + format_number(max) + "] metres");
    };
    glm::dvec3 s;
    const char* p = text.data();
    const char* end = text.data() + text.size();
    for (int k = 0; k < 3; ++k) {
        const auto res = std::from_chars(p, end, s[k]);
        if (res.ec != std::errc() || !(s[k] > 0.0) || !(s[k] <= max)) throw bad();
        p = res.ptr;
        if (k < 2) {
            if (p == end || *p != ',') throw bad();
            ++p;
        }
    }
    if (p != end) throw bad();
    return s;
}

Shard parse_shard(const std::string& text) {
    Shard s;
    const size_t slash = text.find('/');
    const auto num = [&](std::string_view v, uint32_t& out) {
        const auto r = std::from_chars(v.data(), v.data() + v.size(), out);
        return r.ec == std::errc() && r.ptr == v.data() + v.size() && !v.empty();
    };
    if (slash == std::string::npos || !num(std::string_view(text).substr(0, slash), s.k) ||
        !num(std::string_view(text).substr(slash + 1), s.n) || s.n == 0 || s.k >= s.n)
        throw UsageError("--shard " + text + ": expected K/N with 0 <= K < N, e.g. --shard 2/8");
    return s;
}

LevelRange parse_levels(const std::string& text) {
    LevelRange range;
    int& level_min = range.min;
    int& level_max = range.max;
    const auto bad = [&]() -> UsageError {
        return UsageError("--levels " + text + ": expected A:B with 0 <= A <= B <= " + std::to_string(kMaxLevel) + ", e.g. --levels 0:6");
    };
    const auto num = [&](std::string_view v, int& out) {
        const auto r = std::from_chars(v.data(), v.data() + v.size(), out);
        if (v.empty() || r.ec != std::errc() || r.ptr != v.data() + v.size() || out < 0 || out > kMaxLevel) throw bad();
    };
    const size_t colon = text.find(':');
    num(std::string_view(text).substr(0, colon), level_min);
    level_max = level_min;
    if (colon != std::string::npos) num(std::string_view(text).substr(colon + 1), level_max);
    if (level_min > level_max) throw bad();
    return range;
}

int slurm_task_threads() {
    const char* env = std::getenv("SLURM_CPUS_PER_TASK");
    if (!env) return 0;
    int n = 0;
    const auto r = std::from_chars(env, env + std::strlen(env), n);
    return r.ec == std::errc() && *r.ptr == '\0' && n >= 1 && n <= 1024 ? n : 0;
}

} // namespace patchwork::cli
