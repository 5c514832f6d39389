// Stage 5, mesh: the constrained Delaunay triangulation (Delaunay, "Sur la sphère vide", 1934;
// Chew, "Constrained Delaunay triangulations", 1987) of the border chain and the interior
// points, computed by CGAL's Constrained_Delaunay_triangulation_2 with exact predicates.
//
// The tile rectangle is the convex hull of the points (all four corners are border points),
// and every border segment is a constraint, so the border chain is exactly the tile edge
// (DESIGN.md §2, seams). Heights are lifted from the grid. The output is canonical: vertices in
// chain order then interior order, each triangle rotated to start at its smallest index, and
// triangles sorted, so it does not depend on CGAL's internal storage order.
//
// CGAL is included by triangulate.cpp only.
#pragma once

#include "tile/border.hpp"
#include "patchwork/build_context.hpp"
#include "tile/grid_view.hpp"
#include "tile/height_grid.hpp"
#include "tile/point_selection.hpp"
#include "patchwork/tile_mesh.hpp"

#include <span>

namespace patchwork {

struct TriangulateOptions {
    /// Run CGAL's own validity check (combinatorial and constrained-Delaunay); costs about as
    /// much as the triangulation. For tests.
    bool check_validity = false;
};

struct TriangulationReport {
    bool checked = false;  ///< the validity check ran
    bool valid = false;    ///< CGAL's is_valid() passed (meaningful when checked)
};

/// Triangulates border + interior into `out` (positions and indices; normals and colours are
/// left empty for the shade stage). `constraints` (field boundaries) are inserted as
/// constrained edges; their interior ends become vertices after the interior points.
void triangulate(BuildContext& ctx, const HeightGrid& grid, const BorderPoints& border,
                 const PointSet& interior, TileMesh& out, const TriangulateOptions& options = {},
                 TriangulationReport* report = nullptr, std::span<const GridSegment> constraints = {});

} // namespace patchwork
