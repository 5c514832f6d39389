// Private to src/tile: the CGAL constrained Delaunay triangulation type Patchwork uses.
// Included only by triangulate.cpp and greedy_mesher.cpp (CGAL headers are heavy).
#pragma once

// CGAL's containers allocate through CGAL_ALLOCATOR; a triangulation is built per tile, and
// its vertex and face blocks come from oneTBB's scalable allocator, counted (scratch_vector.hpp).
// It must be defined before any CGAL header: this file is the only one that includes CGAL.
#ifdef CGAL_MEMORY_H
#error "cgal_cdt.hpp must be included before any other CGAL header"
#endif
#include "patchwork/scratch_vector.hpp"
#define CGAL_ALLOCATOR(T) patchwork::ScratchAllocator<T>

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
using CdtBase = CGAL::Constrained_Delaunay_triangulation_2<Kernel, Tds, CGAL::No_constraint_intersection_requiring_constructions_tag>;

/// CGAL's triangulation with constrain() added.
class Cdt : public CdtBase {
public:
    using CdtBase::CdtBase;
    /// insert_constraint(va, vb), with its first case short: where va–vb is already an edge of
    /// the triangulation it is marked constrained (CGAL's own mark_constraint, which is what
    /// insert_constraint does for such an edge) without the std::stack (a deque: two
    /// allocations) that insert_constraint makes for every call. A tile's border chain is a
    /// hundred hull edges.
    void constrain(Vertex_handle va, Vertex_handle vb) {
        Vertex_handle reached;
        Face_handle f;
        int i = 0;
        if (includes_edge(va, vb, reached, f, i) && reached == vb) mark_constraint(f, i);
        else insert_constraint(va, vb);
    }
};
using Point = Kernel::Point_2;

} // namespace patchwork::cgal
