// Stage 6, shade: one normal and one colour per triangle (flat shading, the paper's look).
#pragma once

#include "patchwork/build_context.hpp"
#include "tile/color_mapper.hpp"
#include "tile/face_normal.hpp"
#include "patchwork/tile_mesh.hpp"

namespace patchwork {

/// Fills mesh.face_normals (unit, y up) and mesh.face_colors from the triangles' centroid
/// heights and normals.
void shade(BuildContext& ctx, const ColorMapper& mapper, TileMesh& mesh);

} // namespace patchwork
