#include "patchwork/color_space.hpp"

#include <array>
#include <cmath>

namespace patchwork {

namespace {

float transfer(int c) {
    const double v = c / 255.0;
    return static_cast<float>(v <= 0.04045 ? v / 12.92 : std::pow((v + 0.055) / 1.055, 2.4));
}

// The 256 values, computed once: a tile's GLB converts three channels of every triangle corner,
// and std::pow was a fifth of its time.
const std::array<float, 256> kLinear = [] {
    std::array<float, 256> t{};
    for (int c = 0; c < 256; ++c) t[static_cast<size_t>(c)] = transfer(c);
    return t;
}();

} // namespace

float srgb8_to_linear(uint8_t c) { return kLinear[c]; }

} // namespace patchwork
