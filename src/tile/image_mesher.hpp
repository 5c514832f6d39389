// Meshing a standalone heightmap image to an error bound, as the hmm tool does (Fogleman's
// "hmm", greedy insertion after Garland & Heckbert 1995): heights are pixel/65535 (16-bit) or
// pixel/255 (8-bit), errors are in those units, and pixel (x, y) becomes the vertex
// (x, H-1-y, h) — image rows run down, the mesh's y runs up.
#pragma once

#include "tile/greedy_mesher.hpp"
#include "tile/grid_view.hpp"

#include <glm/vec3.hpp>

#include <vector>

namespace patchwork {

/// The image is meshed in blocks of about this many cells per side, in parallel (oneTBB).
/// Blocks share their sides like tiles do: each side's points come from the 1-D greedy rule
/// on that side alone, so the blocks meet exactly and the error bound holds everywhere. The
/// layout depends only on the image size, so the mesh is the same whatever the thread count.
inline constexpr int kImageBlockCells = 64;

struct ImageMesh {
    std::vector<glm::vec3> positions;  ///< (x, H-1-y, h)
    std::vector<uint32_t> indices;     ///< counter-clockwise seen from +z
    size_t border_vertices = 0;
    bool budget_reached = false;
    double mesh_ms = 0.0;              ///< time spent choosing the border and meshing
};

/// Meshes the image `grid` (row 0 = the image's top row) with vertical error at most max_error,
/// stopping early at max_triangles (0 = unlimited; shared between blocks by area).
ImageMesh mesh_image(const GridView& grid, double max_error, uint64_t max_triangles);

} // namespace patchwork
