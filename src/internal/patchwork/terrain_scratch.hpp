// Scratch buffers of the height function's batch path (Fbm::grid, Terrain::height_grid),
// reused from one call to the next. Internal: the public noise.hpp and terrain.hpp only
// declare them.
#pragma once

#include "patchwork/noise.hpp"
#include "patchwork/scratch_vector.hpp"
#include "patchwork/terrain.hpp"

#include <cstdint>

namespace patchwork {

struct FbmScratch {
    ScratchVector<int64_t> cell_x, cell_z;
    ScratchVector<double> frac_x, frac_z, fade_x, fade_z;
    ScratchVector<double> grad_x, grad_z;
    ScratchVector<double> corners;  // a lattice row's corner gradients per column (Fbm::grid)
};

struct TerrainScratch {
    FbmScratch fbm;
    ScratchVector<double> detail, biome;
};

} // namespace patchwork
