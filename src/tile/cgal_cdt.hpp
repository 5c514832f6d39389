// Private to src/tile: the CGAL constrained Delaunay triangulation type Patchwork uses.
// Included only by triangulate.cpp and greedy_mesher.cpp (CGAL headers are heavy).
#pragma once

// CGAL's containers allocate through CGAL_ALLOCATOR; a triangulation is built per tile, and
// its vertex and face blocks come from oneTBB's scalable allocator, counted (scratch_vector.hpp).
// It must be defined before any CGAL header: this file is the only one that includes CGAL.
#ifdef CGAL_MEMORY_H
#error "cgal_cdt.hpp must be included before any other CGAL header"
#endif
#include "core/scratch_vector.hpp"
#define CGAL_ALLOCATOR(T) patchwork::ScratchAllocator<T>

#include <CGAL/Constrained_Delaunay_triangulation_2.h>
#include <CGAL/Exact_predicates_inexact_constructions_kernel.h>
#include <CGAL/Triangulation_face_base_with_info_2.h>
#include <CGAL/Triangulation_vertex_base_with_info_2.h>

#include <glm/vec2.hpp>

#include <cassert>
#include <cstdint>

namespace patchwork::cgal {

/// > 0 when d lies inside the circle through the counter-clockwise a, b, c; 0 when the four are
/// co-circular. Exact in integers of type T: 128 bits for coordinates below 2^24, 64 bits below
/// 2^13 (differences below 2^13, squared lengths and cross products below 2^27, the sum of
/// three products below 2^56).
template <class T>
inline T in_circle(glm::ivec2 a, glm::ivec2 b, glm::ivec2 c, glm::ivec2 d) {
    const T adx = a.x - d.x, ady = a.y - d.y, bdx = b.x - d.x, bdy = b.y - d.y, cdx = c.x - d.x, cdy = c.y - d.y;
    const T al = adx * adx + ady * ady, bl = bdx * bdx + bdy * bdy, cl = cdx * cdx + cdy * cdy;
    return al * (bdx * cdy - cdx * bdy) - bl * (adx * cdy - cdx * ady) + cl * (adx * bdy - bdx * ady);
}

/// CGAL's Epick, with two additions to its in-circle test, for the greedy mesher:
/// * it can count the tests that find four points on one circle. The mesher settles such
///   diagonals by error after each insertion, and CGAL's insertion has already put every edge
///   it leaves opposite the new vertex through this test, so an insertion that counted none has
///   nothing to settle (GreedyMesher::run);
/// * where every point is a grid sample with coordinates below 2^13 (the mesher's grids), it is
///   in_circle in 64-bit integers: the same exact sign as Epick's filtered test, which spent
///   ~150 instructions a call on its floating-point filter and, for every co-circular four (a
///   grid has many), its exact fallback.
/// Default-constructed, as the plain triangulation and CGAL's own helpers make it, it is Epick's
/// test and counts nothing.
struct Kernel : CGAL::Exact_predicates_inexact_constructions_kernel {
    using Epick = CGAL::Exact_predicates_inexact_constructions_kernel;
    struct Side_of_oriented_circle_2 {
        Epick::Side_of_oriented_circle_2 exact;
        uint32_t* cocircular;
        bool small_integers;
        CGAL::Oriented_side operator()(const Epick::Point_2& p, const Epick::Point_2& q, const Epick::Point_2& r,
                                       const Epick::Point_2& t) const {
            CGAL::Oriented_side side;
            if (small_integers) {
                const auto sample = [](const Epick::Point_2& a) { return glm::ivec2(static_cast<int>(a.x()), static_cast<int>(a.y())); };
                const int64_t d = in_circle<int64_t>(sample(p), sample(q), sample(r), sample(t));
                side = d > 0 ? CGAL::ON_POSITIVE_SIDE : d < 0 ? CGAL::ON_NEGATIVE_SIDE : CGAL::ON_ORIENTED_BOUNDARY;
                assert(side == exact(p, q, r, t) && "cgal::Kernel: the integer in-circle test disagrees with Epick's");
            } else {
                side = exact(p, q, r, t);
            }
            if (cocircular && side == CGAL::ON_ORIENTED_BOUNDARY) ++*cocircular;
            return side;
        }
    };
    Kernel() = default;
    /// Counts into *cocircular (owned by the caller, outliving every copy of this kernel).
    /// small_integers: every point will be a sample (integer coordinates) in [0, 8192).
    Kernel(uint32_t* cocircular, bool small_integers) : cocircular_(cocircular), small_integers_(small_integers) {}
    Side_of_oriented_circle_2 side_of_oriented_circle_2_object() const {
        return {Epick::side_of_oriented_circle_2_object(), cocircular_, small_integers_};
    }

private:
    uint32_t* cocircular_ = nullptr;
    bool small_integers_ = false;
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
