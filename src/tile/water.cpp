#include "tile/water.hpp"

#include "core/det_math.hpp"

#include <algorithm>

namespace patchwork {

void build_water(BuildContext& ctx, const WorldParams& params, const HeightGrid& g, WaterScratch& scratch, TileMesh& out) {
    ScopedStageTimer timer(ctx, Stage::Water);
    out.clear();
    const float level = static_cast<float>(params.water.level_m);
    if (g.min_m >= level) return;

    // Shallow to deep over kTintDepth metres (× scale.y): turquoise shallows, blue deeps.
    constexpr double kTintDepth = 15.0;
    const auto tint = [&](double depth) {
        const double t = smoothstep(0.0, kTintDepth * params.scale.y, depth);
        const auto shade = [&](double shallow, double deep) { return static_cast<uint8_t>(lerp(shallow, deep, t) * 255.0 + 0.5); };
        return glm::u8vec3{shade(0.30, 0.10), shade(0.64, 0.32), shade(0.78, 0.56)};
    };
    const int n = g.samples;
    const int cells = static_cast<int>(std::min<int64_t>(params.water.cells_per_tile, n - 1));
    std::vector<int>& edge = scratch.cell_edges;
    edge.resize(static_cast<size_t>(cells) + 1);
    for (int c = 0; c <= cells; ++c) edge[c] = static_cast<int>(static_cast<int64_t>(c) * (n - 1) / cells);

    // Each cell's lowest sample. A minimum is exact in any order, so each row is taken eight
    // samples at a time in eight running minima (vector instructions; a single running minimum
    // stays scalar, and this loop was 5% of a level-6 tile).
    const GridView tile = g.tile_view();
    const auto lowest_in = [&](int i0, int i1, int j0, int j1) {
        constexpr int kLanes = 8;
        float lanes[kLanes];
        for (float& v : lanes) v = tile.at(i0, j0);
        float lowest = lanes[0];
        const int count = i1 - i0 + 1;
        for (int j = j0; j <= j1; ++j) {
            const float* row = tile.data + static_cast<size_t>(j) * tile.stride + static_cast<size_t>(i0);
            int k = 0;
            for (; k + kLanes <= count; k += kLanes)
                for (int l = 0; l < kLanes; ++l) lanes[l] = std::min(lanes[l], row[k + l]);
            for (; k < count; ++k) lowest = std::min(lowest, row[k]);
        }
        for (float v : lanes) lowest = std::min(lowest, v);
        return lowest;
    };
    for (int b = 0; b < cells; ++b)
        for (int a = 0; a < cells; ++a) {
            const float lowest = lowest_in(edge[a], edge[a + 1], edge[b], edge[b + 1]);
            if (!(lowest < level)) continue;

            const auto base = static_cast<uint32_t>(out.positions.size());
            const float x0 = g.local_coord(edge[a]), x1 = g.local_coord(edge[a + 1]);
            const float z0 = g.local_coord(edge[b]), z1 = g.local_coord(edge[b + 1]);
            out.positions.insert(out.positions.end(), {{x0, level, z0}, {x1, level, z0}, {x1, level, z1}, {x0, level, z1}});
            // The smooth tint: the depth at each corner sample (shared by the quads and tiles
            // around it), so from the air the water shades gradually instead of in 16 m cells.
            for (const auto& [i, j] : {std::pair{edge[a], edge[b]}, {edge[a + 1], edge[b]}, {edge[a + 1], edge[b + 1]}, {edge[a], edge[b + 1]}})
                out.vertex_colors.push_back(tint(static_cast<double>(level) - g.height(i, j)));
            // Front faces up: (x0,z0) → (x0,z1) → (x1,z1) is counter-clockwise seen from above.
            out.indices.insert(out.indices.end(), {base, base + 3, base + 2, base, base + 2, base + 1});

            const glm::u8vec3 color = tint(static_cast<double>(level) - lowest);
            for (int k = 0; k < 2; ++k) {
                out.face_normals.emplace_back(0.0f, 1.0f, 0.0f);
                out.face_colors.push_back(color);
            }
        }
}

} // namespace patchwork
