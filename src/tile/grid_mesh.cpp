#include "tile/grid_mesh.hpp"

#include "tile/shade.hpp"

#include <cmath>

namespace patchwork {

TileMesh grid_mesh(int width, int height, std::span<const float> values, const glm::dvec3& scale,
                   const ColorMapper& mapper) {
    TileMesh m;
    m.positions.reserve(static_cast<size_t>(width) * height);
    for (int y = 0; y < height; ++y)
        for (int x = 0; x < width; ++x)
            m.positions.emplace_back(static_cast<float>(x * scale.x),
                                     static_cast<float>(values[static_cast<size_t>(y) * width + x] * scale.y),
                                     static_cast<float>(y * scale.z));
    m.indices.reserve(static_cast<size_t>(width - 1) * (height - 1) * 6);
    for (int y = 0; y + 1 < height; ++y)
        for (int x = 0; x + 1 < width; ++x) {
            const uint32_t a = static_cast<uint32_t>(y * width + x), b = a + 1;
            const uint32_t c = a + static_cast<uint32_t>(width), d = c + 1;
            // a=(x,y) b=(x+1,y) c=(x,y+1) d=(x+1,y+1); front faces up (counter-clockwise from above).
            const float ad = std::abs(m.positions[a].y - m.positions[d].y);
            const float bc = std::abs(m.positions[b].y - m.positions[c].y);
            if (ad <= bc) m.indices.insert(m.indices.end(), {a, c, d, a, d, b});
            else m.indices.insert(m.indices.end(), {a, c, b, b, c, d});
        }
    BuildContext ctx;
    shade(ctx, mapper, m);
    return m;
}

} // namespace patchwork
