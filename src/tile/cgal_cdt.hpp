// Private to src/tile: the CGAL constrained Delaunay triangulation type Patchwork uses.
// Included only by triangulate.cpp and greedy_mesher.cpp (CGAL headers are heavy).
#pragma once

// CGAL's containers allocate through CGAL_ALLOCATOR; a triangulation is built per tile, and
// its vertex and face blocks come from oneTBB's scalable allocator, counted (scratch_vector.hpp).
// It must be defined before any CGAL header: this file is the only one that includes CGAL.
#ifdef CGAL_MEMORY_H
#error "cgal_cdt.hpp must be included before any other CGAL header"
#endif
#include "patchwork/grid_view.hpp"
#include "patchwork/scratch_vector.hpp"
#define CGAL_ALLOCATOR(T) patchwork::ScratchAllocator<T>

#include <CGAL/Constrained_Delaunay_triangulation_2.h>
#include <CGAL/Exact_predicates_inexact_constructions_kernel.h>
#include <CGAL/Triangulation_face_base_with_info_2.h>
#include <CGAL/Triangulation_vertex_base_with_info_2.h>

#include <cstdint>

namespace patchwork::cgal {

/// CGAL's kernel with the triangulation's two busiest predicates computed exactly in integers.
/// Every point a Patchwork triangulation holds is a grid sample: integral coordinates below
/// 2^24 in magnitude, and no constraint intersection ever constructs another
/// (No_constraint_intersection_requiring_constructions_tag below). CGAL's filtered predicates
/// try floating point first and, where its error bound cannot decide, interval arithmetic
/// under a switched rounding mode: on a grid, where collinear triples and co-circular
/// quadruples are everywhere (every square of four samples is one), that fallback was the
/// larger part of the in-circle test's cost, itself 15% of meshing a 257² image. Both are
/// exact, so they return the same signs and the triangulation is the same, face for face
/// (tests/test_grid_kernel.cpp compares them on every kind of configuration).
struct GridKernel : CGAL::Exact_predicates_inexact_constructions_kernel {
    using Base = CGAL::Exact_predicates_inexact_constructions_kernel;
    static glm::ivec2 sample(const Base::Point_2& p) { return {static_cast<int>(p.x()), static_cast<int>(p.y())}; }

    struct Orientation_2 {
        using result_type = CGAL::Orientation;
        CGAL::Orientation operator()(const Base::Point_2& p, const Base::Point_2& q, const Base::Point_2& r) const {
            const int64_t o = orient(sample(p), sample(q), sample(r));
            return o > 0 ? CGAL::LEFT_TURN : (o < 0 ? CGAL::RIGHT_TURN : CGAL::COLLINEAR);
        }
    };
    /// ON_POSITIVE_SIDE where t lies inside the circle through p, q, r taken counter-clockwise
    /// (outside for a clockwise p, q, r), as CGAL's own.
    struct Side_of_oriented_circle_2 {
        using result_type = CGAL::Oriented_side;
        CGAL::Oriented_side operator()(const Base::Point_2& p, const Base::Point_2& q, const Base::Point_2& r,
                                       const Base::Point_2& t) const {
            return static_cast<CGAL::Oriented_side>(in_circle_sign(sample(p), sample(q), sample(r), sample(t)));
        }
    };
    Orientation_2 orientation_2_object() const { return {}; }
    Side_of_oriented_circle_2 side_of_oriented_circle_2_object() const { return {}; }
};
using Kernel = GridKernel;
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
