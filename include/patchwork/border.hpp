// Stage 2, border: the vertices on the four tile edges, each edge chosen from that edge alone.
//
// An edge is named by the lower-left corner of its line and its direction, so the two tiles
// that share it name it the same. Its points are chosen from the height profile along it
// (global samples, the same bits in both tiles) alone:
//  * adaptive mode: the 1-D greedy insertion (greedy_edge_samples) to the mesh's error bound;
//  * paper mode: the interior's sampler (paper_sample) on the 1-D change of slope, with random
//    keys from the edge's global sample indices.
// Both neighbours therefore produce bit-identical border vertices (DESIGN.md §2, seams).
//
//      (0,N-1) ◄──── top: line z+1, along x ──── (N-1,N-1)
//         │                                          ▲
//   left: line x, along z               right: line x+1, along z
//         ▼                                          │
//      (0,0) ──── bottom: line z, along x ────► (N-1,0)
//
// The chain starts at local sample (0, 0) and runs along +x first (the arrows), so consecutive
// chain points are the constrained border segments.
#pragma once

#include "patchwork/build_context.hpp"
#include "patchwork/fields.hpp"
#include "patchwork/height_grid.hpp"
#include "patchwork/point_selection.hpp"
#include "patchwork/world_params.hpp"

#include <glm/vec2.hpp>

#include <span>
#include <vector>

namespace patchwork {

/// The border chain as local sample indices (i, j); each corner appears once.
struct BorderPoints {
    std::vector<glm::ivec2> chain;
};

/// Chooses the samples along one edge from its height profile (N heights, in order of
/// increasing global index) and its global start index along the edge; `line` is the global
/// sample index of the edge's line on the other axis and `along_x` its direction. Returns
/// ascending positions in [0, N-1], always including 0 and N-1.
void select_edge_samples(const WorldParams& params, std::span<const float> profile,
                         int64_t start, int64_t line, bool along_x, SamplingScratch& scratch,
                         std::vector<int>& out);

/// Builds the border chain of a tile. max_error_m is the adaptive mode's error bound; every
/// field crossing in `fields` becomes a border vertex (each side is chosen piece by piece
/// between its crossings, which both neighbours share).
void select_border(BuildContext& ctx, const WorldParams& params, const HeightGrid& grid,
                   double max_error_m, const TileFields& fields, SamplingScratch& scratch, BorderPoints& out);

} // namespace patchwork
