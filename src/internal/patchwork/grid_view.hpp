// GridView: a read-only view of a rectangular grid of heights, for the meshers and the error
// measurement. Sample (i, j) is column i, row j; heights are in whatever unit the caller uses
// (metres for tiles, pixel/65535 for images). The view does not own the data.
#pragma once

#include <glm/vec2.hpp>

#include <cstddef>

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

} // namespace patchwork
