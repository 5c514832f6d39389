#include "patchwork/height_grid.hpp"

#include <cmath>

namespace patchwork {

void sample_heights(BuildContext& ctx, const Terrain& terrain, TileCoord coord,
                    TerrainScratch& scratch, HeightGrid& g) {
    ScopedStageTimer timer(ctx, Stage::Heights);
    const WorldParams& p = terrain.params();
    g.coord = coord;
    g.samples = static_cast<int>(p.tile.samples);
    g.spacing_m = p.sample_spacing_m();
    g.size_m = p.tile.size_m;
    g.ix0 = coord.x * (p.tile.samples - 1);
    g.iz0 = coord.z * (p.tile.samples - 1);

    const int n = g.samples, w = g.stride();
    g.heights.resize(static_cast<size_t>(w) * w);
    terrain.height_grid(g.ix0 - HeightGrid::kApron, g.iz0 - HeightGrid::kApron, w, w,
                        g.heights.data(), scratch);

    // Central differences over two samples; normals are unit vectors with y up.
    g.normals.resize(static_cast<size_t>(n) * n);
    const double inv2s = 1.0 / (2.0 * g.spacing_m);
    float lo = g.height(0, 0), hi = lo;
    for (int j = 0; j < n; ++j)
        for (int i = 0; i < n; ++i) {
            const double dx = (static_cast<double>(g.height(i + 1, j)) - g.height(i - 1, j)) * inv2s;
            const double dz = (static_cast<double>(g.height(i, j + 1)) - g.height(i, j - 1)) * inv2s;
            const double inv_len = 1.0 / std::sqrt(dx * dx + 1.0 + dz * dz);
            g.normals[static_cast<size_t>(j) * n + i] =
                glm::vec3(static_cast<float>(-dx * inv_len), static_cast<float>(inv_len),
                          static_cast<float>(-dz * inv_len));
            const float h = g.height(i, j);
            lo = h < lo ? h : lo;
            hi = h > hi ? h : hi;
        }
    g.min_m = lo;
    g.max_m = hi;
}

} // namespace patchwork
