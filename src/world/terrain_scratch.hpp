// What the height function's batch path (Fbm::grid, Terrain::height_grid) keeps in its scratch
// from one call to the next. Internal: the public noise.hpp and terrain.hpp hold them behind
// FbmScratch and TerrainScratch.
#pragma once

#include "patchwork/noise.hpp"
#include "core/scratch_vector.hpp"
#include "patchwork/terrain.hpp"

#include <cstdint>

namespace patchwork {

struct FbmScratch::Buffers {
    // The columns' lattice cells, offsets and fades, octave after octave (nx each). They depend
    // on the columns and the octaves' frequencies only, so they are kept for the next call over
    // the same columns: a tile's heights come in strips of rows that all share them
    // (Terrain::height_grid), which computed them again for every strip.
    ScratchVector<int64_t> cell_x;
    ScratchVector<double> frac_x, fade_x;
    ScratchVector<int64_t> columns_freq;  // the octaves' freq_x they were computed for (empty: none)
    int64_t columns_ix0 = 0, columns_step = 0;
    int columns_nx = 0;

    ScratchVector<int64_t> cell_z;
    ScratchVector<double> frac_z, fade_z;
    ScratchVector<double> grad_x, grad_z;
    ScratchVector<double> corners;  // a lattice row's corner gradients per column (Fbm::grid)
};

struct TerrainScratch::Buffers {
    FbmScratch detail_fbm, biome_fbm;  // one each, so each keeps its columns from strip to strip
    ScratchVector<double> detail, biome;
};

} // namespace patchwork
