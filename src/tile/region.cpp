#include "patchwork/region.hpp"

#include "patchwork/error.hpp"

#include <charconv>

namespace patchwork {

std::vector<TileCoord> TileRegion::coords() const {
    std::vector<TileCoord> out;
    out.reserve(static_cast<size_t>(tile_count()));
    for (int64_t z = z0; z <= z1; ++z)
        for (int64_t x = x0; x <= x1; ++x) out.push_back({x, z});
    return out;
}

TileRegion parse_region(std::string_view text) {
    const auto fail = [&](const std::string& why) -> TileRegion {
        throw Error("bad region '" + std::string(text) + "': " + why + " (expected X0:X1,Z0:Z1, e.g. -1:1,-1:1)");
    };
    const size_t comma = text.find(',');
    if (comma == std::string_view::npos) return fail("missing ','");
    int64_t v[4];
    const std::string_view parts[2] = {text.substr(0, comma), text.substr(comma + 1)};
    for (int a = 0; a < 2; ++a) {
        const size_t colon = parts[a].find(':');
        if (colon == std::string_view::npos) return fail("missing ':'");
        const std::string_view nums[2] = {parts[a].substr(0, colon), parts[a].substr(colon + 1)};
        for (int b = 0; b < 2; ++b) {
            const auto res = std::from_chars(nums[b].data(), nums[b].data() + nums[b].size(), v[2 * a + b]);
            if (res.ec != std::errc() || res.ptr != nums[b].data() + nums[b].size() || nums[b].empty())
                return fail(std::string(1, '\'').append(nums[b]).append("' is not a 64-bit integer"));
        }
    }
    const TileRegion r{v[0], v[1], v[2], v[3]};
    if (const std::string why = region_problem(r); !why.empty()) return fail(why);
    return r;
}

std::string region_problem(const TileRegion& r) {
    if (r.x0 > r.x1) return "X0 > X1";
    if (r.z0 > r.z1) return "Z0 > Z1";
    // Tiles exist where their global sample indices fit in int64 (the `tile` command's limit).
    for (int64_t c : {r.x0, r.x1, r.z0, r.z1})
        if (c < -kMaxTileCoord || c > kMaxTileCoord)
            return "coordinate " + std::to_string(c) + " is outside the world (|x|, |z| <= " + std::to_string(kMaxTileCoord) + ")";
    // Each axis below 2^31 tiles, so that tile_count() (up to 2^62) cannot overflow.
    if (r.x1 - r.x0 >= (int64_t{1} << 31) || r.z1 - r.z0 >= (int64_t{1} << 31)) return "2^31 or more tiles along an axis";
    return {};
}

std::string to_string(const TileRegion& r) {
    return std::to_string(r.x0) + ":" + std::to_string(r.x1) + "," + std::to_string(r.z0) + ":" + std::to_string(r.z1);
}

} // namespace patchwork
