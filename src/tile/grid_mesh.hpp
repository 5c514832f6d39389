// A full-resolution, flat-shaded triangle mesh of a regular height grid: the paper's first
// milestone (a heightfield OBJ from a greyscale image), before any simplification.
#pragma once

#include "tile/color_mapper.hpp"
#include "patchwork/tile_mesh.hpp"

#include <glm/vec3.hpp>

#include <span>

namespace patchwork {

/// Meshes a width×height grid of heights (values, row-major; row 0 at z = 0) with two
/// triangles per cell. Sample (x, y) lands at (x*scale.x, value*scale.y, y*scale.z) metres.
/// Each cell is split along the diagonal whose end heights differ less (the better fit).
/// Colours come from `mapper`. Cost: 2 (width-1)(height-1) triangles.
TileMesh grid_mesh(int width, int height, std::span<const float> values, const glm::dvec3& scale,
                   const ColorMapper& mapper);

} // namespace patchwork
