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

} // namespace patchwork
