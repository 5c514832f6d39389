#include "serve/ground_heights.hpp"

#include "serve/request_path.hpp"

#include <nlohmann/json.hpp>

#include <algorithm>
#include <charconv>
#include <cmath>
#include <optional>
#include <string>
#include <vector>

namespace patchwork::serve {

namespace {

// One coordinate: a finite decimal number, all of `text`, within the bound (−0 reads as 0).
std::optional<double> coordinate(std::string_view text) {
    double v = 0.0;
    if (!text.empty() && text.front() == '+') text.remove_prefix(1);
    const auto [end, ec] = std::from_chars(text.data(), text.data() + text.size(), v);
    if (text.empty() || ec != std::errc() || end != text.data() + text.size() || !std::isfinite(v) ||
        std::abs(v) > kMaxHeightCoordinateM)
        return std::nullopt;
    return v + 0.0;
}

// The value of the query's `at` parameter (percent-decoded), or nullopt when it has none.
std::optional<std::string> at_parameter(std::string_view query) {
    std::optional<std::string> at;
    size_t start = 0;
    while (start <= query.size()) {
        const size_t end = std::min(query.find('&', start), query.size());
        const std::string_view item = query.substr(start, end - start);
        if (item.substr(0, 3) == "at=") at = percent_decoded(item.substr(3));
        start = end + 1;
    }
    return at;
}

} // namespace

HttpResponse ground_heights(const Terrain& terrain, std::string_view query) {
    const std::optional<std::string> at = at_parameter(query);
    if (!at) return HttpResponse::plain(400, "/height needs at=X,Z (world metres; several points as X,Z;X,Z)");
    std::vector<std::pair<double, double>> points;
    size_t start = 0;
    const std::string_view list = *at;
    while (start <= list.size()) {
        const size_t end = std::min(list.find(';', start), list.size());
        const std::string_view point = list.substr(start, end - start);
        start = end + 1;
        if (points.size() == kMaxHeightPoints)
            return HttpResponse::plain(400, "/height takes at most " + std::to_string(kMaxHeightPoints) + " points a request");
        const size_t comma = point.find(',');
        const std::optional<double> x = comma == std::string_view::npos ? std::nullopt : coordinate(point.substr(0, comma));
        const std::optional<double> z = comma == std::string_view::npos ? std::nullopt : coordinate(point.substr(comma + 1));
        if (!x || !z)
            return HttpResponse::plain(400, "/height: point " + std::to_string(points.size() + 1) + " '" + std::string(point.substr(0, 64)) +
                                                "' is not X,Z (two finite numbers of metres within ±1e9)");
        points.emplace_back(*x, *z);
    }
    const double water = terrain.params().water.level_m;
    nlohmann::json ground = nlohmann::json::array(), height = nlohmann::json::array();
    for (const auto& [x, z] : points) {
        const double h = terrain.height_at_m(x, z);
        ground.push_back(std::max(h, water));
        height.push_back(h);
    }
    HttpResponse r;
    r.text = nlohmann::json{{"ground_m", ground}, {"terrain_m", height}, {"water_m", water}}.dump();
    r.set("Content-Type", "application/json");
    // The heights are the world's, and a server may be restarted with another world at the same URL.
    r.set("Cache-Control", "no-cache");
    return r;
}

} // namespace patchwork::serve
