// Stage 3, points: which interior grid samples become mesh vertices.
//
// The paper's sampler ("Procedurally Generating Stylized Farmland Scenes", Subbiah et al.):
//  * threshold sampling keeps the samples whose surface normal changes most against their four
//    neighbours (change = 1 - min cos(angle), above sampling.threshold);
//  * importance sampling picks, at random, samples whose change is at or below the threshold,
//    so flat ground still gets vertices;
//  * random sampling picks any remaining samples at random, for variety.
// The budget is sampling.density × the interior sample count, split between the three by the
// mix weights (normalised). A share threshold sampling cannot fill moves to importance
// sampling. "At random" means: smallest counter-based hash keys of the samples' global
// indices, so the choice is a pure function of the world and the tile.
#pragma once

#include "patchwork/build_context.hpp"
#include "tile/height_grid.hpp"
#include "patchwork/world_params.hpp"

#include <glm/vec2.hpp>

#include <cstdint>
#include <span>
#include <vector>

namespace patchwork {

/// Interior points as local sample indices (i, j), both in [1, N-2], sorted by (j, i).
struct PointSet {
    std::vector<glm::ivec2> samples;
};

/// Reusable buffers for the samplers.
struct SamplingScratch {
    std::vector<float> change;
    std::vector<uint64_t> key;
    std::vector<uint32_t> order, chosen;
    std::vector<uint8_t> taken;
};

/// The three samplers over a list of candidates: change[k] is candidate k's normal change,
/// key[k] its random key. Writes the chosen candidate indices, ascending, to scratch.chosen.
/// At most `budget` candidates are chosen.
void paper_sample(std::span<const float> change, std::span<const uint64_t> key, size_t budget,
                  const WorldParams::Sampling& sampling, SamplingScratch& scratch);

/// Selects the interior points of a tile.
void select_interior_points(BuildContext& ctx, const WorldParams& params, const HeightGrid& grid,
                            SamplingScratch& scratch, PointSet& out);

} // namespace patchwork
