// Heightfields from greyscale images (8- or 16-bit PNG; colour images are reduced to their
// luminance), read with stb_image.
#pragma once

#include "patchwork/grid_view.hpp"

#include <string>
#include <vector>

namespace patchwork {

struct ImageHeightfield {
    int width = 0;
    int height = 0;
    int bit_depth = 8;          ///< 8 or 16
    std::vector<float> values;  ///< width*height, row-major from the top row; pixel/255 or pixel/65535, in [0, 1]
    float at(int x, int y) const { return values[static_cast<size_t>(y) * width + x]; }
    GridView view() const { return GridView{width, height, values.data(), static_cast<size_t>(width)}; }
};

/// Loads `path`. A missing, unreadable or non-image file, or one smaller than 2×2 pixels,
/// throws patchwork::Error naming the file and the reason.
ImageHeightfield load_heightfield_image(const std::string& path);

} // namespace patchwork
