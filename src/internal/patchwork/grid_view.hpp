// GridView: a read-only view of a rectangular grid of heights, for the meshers and the error
// measurement. Sample (i, j) is column i, row j; heights are in whatever unit the caller uses
// (metres for tiles, pixel/65535 for images). The view does not own the data.
#pragma once

#include <glm/vec2.hpp>

#include <cstddef>
#include <cstdint>

namespace patchwork {

struct GridView {
    int width = 0;              ///< samples per row (i in [0, width))
    int height = 0;             ///< rows (j in [0, height))
    const float* data = nullptr;///< sample (0, 0)
    size_t stride = 0;          ///< floats between the starts of consecutive rows

    float at(int i, int j) const { return data[static_cast<size_t>(j) * stride + static_cast<size_t>(i)]; }
};

/// A segment between two samples of a grid: a constraint for the meshers.
struct GridSegment {
    glm::ivec2 a, b;
};

/// Twice the signed area of the sample triangle (a, b, c): > 0 when counter-clockwise in
/// (i, j). Exact for coordinates below 2^31.
inline int64_t orient(glm::ivec2 a, glm::ivec2 b, glm::ivec2 c) {
    return static_cast<int64_t>(b.x - a.x) * (c.y - a.y) - static_cast<int64_t>(b.y - a.y) * (c.x - a.x);
}

/// > 0 when d lies inside the circle through the counter-clockwise a, b, c, < 0 outside, 0 when
/// the four are co-circular (the signs turn over for a clockwise a, b, c). Exact in integers of
/// type T: 64 bits where every difference from d is below 2^13 (squared lengths and cross
/// products below 2^27, the sum of three products below 2^56), 128 bits below 2^25.
template <class T>
inline T in_circle(glm::ivec2 a, glm::ivec2 b, glm::ivec2 c, glm::ivec2 d) {
    const T adx = a.x - d.x, ady = a.y - d.y, bdx = b.x - d.x, bdy = b.y - d.y, cdx = c.x - d.x, cdy = c.y - d.y;
    const T al = adx * adx + ady * ady, bl = bdx * bdx + bdy * bdy, cl = cdx * cdx + cdy * cdy;
    return al * (bdx * cdy - cdx * bdy) - bl * (adx * cdy - cdx * ady) + cl * (adx * bdy - bdx * ady);
}

/// The sign of in_circle (-1, 0 or 1) for samples of any grid up to 2^24 a side: in 64 bits
/// where the four lie within 2^13 of d on both axes (every tile, and the triangles of any image
/// but its largest), in 128 otherwise.
inline int in_circle_sign(glm::ivec2 a, glm::ivec2 b, glm::ivec2 c, glm::ivec2 d) {
    const auto far = [&](glm::ivec2 p) { return p.x - d.x >= 8192 || d.x - p.x >= 8192 || p.y - d.y >= 8192 || d.y - p.y >= 8192; };
    if (!(far(a) || far(b) || far(c))) {
        const int64_t s = in_circle<int64_t>(a, b, c, d);
        return (s > 0) - (s < 0);
    }
    const __int128 s = in_circle<__int128>(a, b, c, d);
    return (s > 0) - (s < 0);
}

} // namespace patchwork
