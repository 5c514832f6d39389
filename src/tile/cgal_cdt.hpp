// Private to src/tile: the CGAL constrained Delaunay triangulation type Patchwork uses.
// Included only by triangulate.cpp and greedy_mesher.cpp (CGAL headers are heavy).
#pragma once

// CGAL's containers allocate through CGAL_ALLOCATOR; a triangulation is built per tile, and
// its vertex and face blocks come from oneTBB's scalable allocator (scratch_vector.hpp says why).
// It must be defined before any CGAL header: this file is the only one that includes CGAL.
#ifdef CGAL_MEMORY_H
#error "cgal_cdt.hpp must be included before any other CGAL header"
#endif
#include <tbb/scalable_allocator.h>
#define CGAL_ALLOCATOR(T) tbb::scalable_allocator<T>

#include <CGAL/Constrained_Delaunay_triangulation_2.h>
#include <CGAL/Exact_predicates_inexact_constructions_kernel.h>
#include <CGAL/Triangulation_face_base_with_info_2.h>
#include <CGAL/Triangulation_vertex_base_with_info_2.h>

#include <cstdint>

namespace patchwork::cgal {

using Kernel = CGAL::Exact_predicates_inexact_constructions_kernel;
/// What the greedy mesher keeps on each face: its worst interior sample and that sample's
/// error. Unused by the plain triangulation.
struct FaceCandidate {
    float error = -1.0f;          ///< -1: no interior sample inside
    uint32_t sample = UINT32_MAX; ///< row * width + column
};

using VertexBase = CGAL::Triangulation_vertex_base_with_info_2<uint32_t, Kernel>;  // info: our vertex index
using FaceBase = CGAL::Triangulation_face_base_with_info_2<FaceCandidate, Kernel,
                                                           CGAL::Constrained_triangulation_face_base_2<Kernel>>;
using Tds = CGAL::Triangulation_data_structure_2<VertexBase, FaceBase>;
// Constraints may meet at vertices and points may be inserted on them, but no intersection that
// would need a constructed (non-sample) point is allowed: every vertex stays a grid sample.
using Cdt = CGAL::Constrained_Delaunay_triangulation_2<Kernel, Tds, CGAL::No_constraint_intersection_requiring_constructions_tag>;
using Point = Kernel::Point_2;

} // namespace patchwork::cgal
