#include "patchwork/color_space.hpp"

#include <cmath>

namespace patchwork {

float srgb8_to_linear(uint8_t c) {
    const double v = c / 255.0;
    return static_cast<float>(v <= 0.04045 ? v / 12.92 : std::pow((v + 0.055) / 1.055, 2.4));
}

} // namespace patchwork
