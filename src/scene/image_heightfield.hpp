// Heightfields from greyscale images (8- or 16-bit PNG; colour images are reduced to their
// luminance), read with stb_image. Only PNG is read: its chunks are checked to fit the file and
// its size to fit the limits before stb decodes anything.
#pragma once

#include "tile/grid_view.hpp"

#include <cstdint>
#include <span>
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

/// The largest image read: a side of at most 16385 pixels (16384 cells, e.g. hmm's largest maps)
/// and 2^26 pixels in all (256 MiB of heights), checked from the header before decoding.
constexpr int kMaxImageSide = 16385;
constexpr int64_t kMaxImagePixels = int64_t{1} << 26;

/// Loads `path`. A missing, unreadable or non-image file, one smaller than 2×2 pixels or beyond
/// the limits above throws patchwork::Error naming the file and the reason.
ImageHeightfield load_heightfield_image(const std::string& path);

/// The same from the bytes of an image file; `name` is used in messages. Whatever the bytes, it
/// either returns an image within the limits (and at most `max_pixels`, which only lowers the
/// limit: the fuzz target keeps each run fast with it) or throws patchwork::Error.
ImageHeightfield decode_heightfield_image(std::span<const uint8_t> bytes, const std::string& name,
                                          int64_t max_pixels = kMaxImagePixels);

} // namespace patchwork
