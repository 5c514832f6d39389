// How far a tile mesh strays from the terrain: the vertical error at every grid sample.
//
// Each of the N×N samples is located in the triangle that covers it (a brute-force scan of
// each triangle's bounding box) and compared with the plane of that triangle.
#pragma once

#include "patchwork/height_grid.hpp"
#include "patchwork/tile_mesh.hpp"

#include <cstdint>
#include <vector>

namespace patchwork {

struct MeshError {
    double max_m = 0.0;      ///< largest |mesh height - sample height| over all samples, metres
    double rms_m = 0.0;      ///< root mean square of the same, metres
    uint64_t samples = 0;    ///< samples compared (N² when the mesh covers the tile)
    uint64_t uncovered = 0;  ///< samples no triangle covers (0 for a valid tile mesh)
};

/// Measures `mesh` against `grid`. With per_sample set, it receives |error| per sample
/// (N², row-major, z outer; -1 where uncovered).
MeshError measure_mesh_error(const HeightGrid& grid, const TileMesh& mesh,
                             std::vector<float>* per_sample = nullptr);

} // namespace patchwork
