// How far a tile mesh strays from the terrain: the vertical error at every grid sample.
//
// Each of the N×N samples is located in the triangle that covers it (a brute-force scan of
// each triangle's bounding box) and compared with the plane of that triangle.
#pragma once

#include "tile/grid_view.hpp"
#include "tile/height_grid.hpp"
#include "patchwork/tile_mesh.hpp"

#include <cstdint>
#include <span>
#include <vector>

namespace patchwork {

struct MeshError {
    double max_m = 0.0;      ///< largest |mesh height - sample height| over all samples, metres
    double rms_m = 0.0;      ///< root mean square of the same, metres
    uint64_t samples = 0;    ///< samples compared (N² when the mesh covers the tile)
    uint64_t uncovered = 0;  ///< samples no triangle covers (0 for a valid tile mesh)
};

/// Measures a mesh against a grid. `positions` are (column, height, row) in sample units (x and
/// z need not be integers); with per_sample set, it receives |error| per sample (row-major;
/// -1 where uncovered). Units of the errors: the grid's height unit.
MeshError measure_grid_error(const GridView& grid, std::span<const glm::vec3> positions,
                             std::span<const uint32_t> indices, std::vector<float>* per_sample = nullptr);

/// Measures a tile mesh (tile-local metres) against the tile's N×N samples, in metres.
MeshError measure_mesh_error(const HeightGrid& grid, const TileMesh& mesh,
                             std::vector<float>* per_sample = nullptr);

} // namespace patchwork
