// Stage 1, heights: h(x, z) sampled on the tile grid plus a one-sample apron, and per-sample
// normals.
//
//   apron ─┐    local sample i (x) →
//          a a a a a a a
//          a s s s s s a      s: the tile's N×N samples, i, j in [0, N-1]
//          a s s s s s a      a: apron samples (i or j = -1 or N), owned by the neighbours;
//          a s s s s s a         they make the normals on the tile edge the same as the
//          a a a a a a a         neighbour's, and are never meshed
//   local sample j (z) ↓
//
// Sample (i, j) lies at tile-local (i*spacing, j*spacing) metres; the last sample is at exactly
// the tile's size (see local_coord), so the edge coordinates both neighbours use are exact.
//
// A level-L grid (DESIGN.md §8) has the same N×N samples, `step` = 2^L global samples apart:
// local sample (i, j) is global sample (ix0 + i·step, iz0 + j·step), its height h_L.
#pragma once

#include "patchwork/build_context.hpp"
#include "world/terrain_scratch.hpp"
#include "tile/grid_view.hpp"
#include "patchwork/terrain.hpp"
#include "patchwork/tile_coord.hpp"

#include <glm/vec3.hpp>

#include <vector>

namespace patchwork {

struct HeightGrid {
    static constexpr int kApron = 1;

    TileKey key;
    int samples = 0;          ///< N, samples per tile edge
    int64_t step = 1;         ///< global (level-0) samples between two of this grid's: 2^level
    double spacing_m = 1.0;   ///< metres between samples (the world's spacing × step)
    double size_m = 0.0;      ///< tile edge in metres (tile.size_m × step)
    int64_t ix0 = 0, iz0 = 0; ///< global sample index of local sample (0, 0)
    std::vector<float> heights;      ///< (N+2)^2, row-major, z outer, apron included; metres
    std::vector<glm::vec3> normals;  ///< N^2, row-major, z outer; unit, y up (compute_normals; empty before)
    float min_m = 0.0f, max_m = 0.0f; ///< height range over the N×N tile samples

    int stride() const { return samples + 2 * kApron; }
    /// Height at local sample (i, j), i and j in [-1, N].
    float height(int i, int j) const {
        return heights[static_cast<size_t>(j + kApron) * stride() + (i + kApron)];
    }
    const glm::vec3& normal(int i, int j) const { return normals[static_cast<size_t>(j) * samples + i]; }
    /// The N×N tile samples (apron excluded) as a GridView, heights in metres.
    GridView tile_view() const {
        GridView v;
        v.width = v.height = samples;
        v.stride = static_cast<size_t>(stride());
        v.data = heights.data() + static_cast<size_t>(kApron) * v.stride + kApron;
        return v;
    }
    /// Tile-local coordinate of sample index k in metres; exactly size_m for k = N-1.
    float local_coord(int k) const {
        return k == samples - 1 ? static_cast<float>(size_m) : static_cast<float>(k * spacing_m);
    }
};

/// Fills `out` for tile `key` (buffers are reused) but for its normals. Cost: the terrain's
/// batch path over (N+2)^2 samples.
void sample_heights(BuildContext& ctx, const Terrain& terrain, TileKey key,
                    TerrainScratch& scratch, HeightGrid& out);

/// Fills g.normals from g.heights. Only the paper's point sampling reads them: the adaptive
/// mesher does not, and a whole tile of normals is 0.8 MB of fresh memory and ~0.5 ms a tile.
void compute_normals(BuildContext& ctx, HeightGrid& g);

} // namespace patchwork
