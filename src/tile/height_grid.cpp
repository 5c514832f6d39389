#include "tile/height_grid.hpp"
#include "world/terrain_scratch.hpp"

#include <cmath>

namespace patchwork {

void sample_heights(BuildContext& ctx, const Terrain& terrain, TileKey key,
                    TerrainScratch& scratch, HeightGrid& g) {
    ScopedStageTimer timer(ctx, Stage::Heights);
    const WorldParams& p = terrain.params();
    g.key = key;
    g.samples = static_cast<int>(p.tile.samples);
    g.step = key.span();
    // Multiplying by a power of two is exact: level-L spacing is exactly 2^L level-0 spacings.
    g.spacing_m = p.sample_spacing_m() * static_cast<double>(g.step);
    g.size_m = p.tile.size_m * static_cast<double>(g.step);
    g.ix0 = key.x * g.step * (p.tile.samples - 1);
    g.iz0 = key.z * g.step * (p.tile.samples - 1);

    const int n = g.samples, w = g.stride();
    g.heights.resize(static_cast<size_t>(w) * w);
    terrain.height_grid(key.level, g.ix0 - HeightGrid::kApron * g.step, g.iz0 - HeightGrid::kApron * g.step, w, w,
                        g.heights.data(), scratch);

    float lo = g.height(0, 0), hi = lo;
    for (int j = 0; j < n; ++j)
        for (int i = 0; i < n; ++i) {
            const float h = g.height(i, j);
            lo = h < lo ? h : lo;
            hi = h > hi ? h : hi;
        }
    g.min_m = lo;
    g.max_m = hi;
    g.normals.clear();
}

void compute_normals(BuildContext& ctx, HeightGrid& g) {
    ScopedStageTimer timer(ctx, Stage::Points);
    // Central differences over two samples; normals are unit vectors with y up.
    const int n = g.samples;
    g.normals.resize(static_cast<size_t>(n) * n);
    const double inv2s = 1.0 / (2.0 * g.spacing_m);
    for (int j = 0; j < n; ++j)
        for (int i = 0; i < n; ++i) {
            const double dx = (static_cast<double>(g.height(i + 1, j)) - g.height(i - 1, j)) * inv2s;
            const double dz = (static_cast<double>(g.height(i, j + 1)) - g.height(i, j - 1)) * inv2s;
            const double inv_len = 1.0 / std::sqrt(dx * dx + 1.0 + dz * dz);
            g.normals[static_cast<size_t>(j) * n + i] =
                glm::vec3(static_cast<float>(-dx * inv_len), static_cast<float>(inv_len),
                          static_cast<float>(-dz * inv_len));
        }
}

} // namespace patchwork
