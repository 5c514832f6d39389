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

/// CGAL's Epick, with one addition: its in-circle test can count the tests that find four
/// points on one circle. The greedy mesher settles such diagonals by error after each
/// insertion, and CGAL's insertion has already put every edge it leaves opposite the new
/// vertex through this test, so an insertion that counted none has nothing to settle
/// (GreedyMesher::run). Default-constructed, as the plain triangulation and CGAL's own
/// helpers make it, it counts nothing.
struct Kernel : CGAL::Exact_predicates_inexact_constructions_kernel {
    using Epick = CGAL::Exact_predicates_inexact_constructions_kernel;
    struct Side_of_oriented_circle_2 {
        Epick::Side_of_oriented_circle_2 exact;
        uint32_t* cocircular;
        CGAL::Oriented_side operator()(const Epick::Point_2& p, const Epick::Point_2& q, const Epick::Point_2& r,
                                       const Epick::Point_2& t) const {
            const CGAL::Oriented_side side = exact(p, q, r, t);
            if (cocircular && side == CGAL::ON_ORIENTED_BOUNDARY) ++*cocircular;
            return side;
        }
    };
    Kernel() = default;
    /// Counts into *cocircular (owned by the caller, outliving every copy of this kernel).
    explicit Kernel(uint32_t* cocircular) : cocircular_(cocircular) {}
    Side_of_oriented_circle_2 side_of_oriented_circle_2_object() const {
        return {Epick::side_of_oriented_circle_2_object(), cocircular_};
    }

private:
    uint32_t* cocircular_ = nullptr;
};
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
