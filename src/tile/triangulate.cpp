// One of the two files that include CGAL (DESIGN.md §3; the other is greedy_mesher.cpp).
#include "patchwork/triangulate.hpp"

#include "cgal_cdt.hpp"

#include <algorithm>
#include <array>
#include <cassert>

namespace patchwork {

using cgal::Cdt;
using cgal::Point;

void triangulate(BuildContext& ctx, const HeightGrid& g, const BorderPoints& border,
                 const PointSet& interior, TileMesh& out, const TriangulateOptions& options,
                 TriangulationReport* report) {
    ScopedStageTimer timer(ctx, Stage::Mesh);
    const uint32_t nb = static_cast<uint32_t>(border.chain.size());
    const uint32_t total = nb + static_cast<uint32_t>(interior.samples.size());
    assert(nb >= 4 && "triangulate(): the border chain must hold at least the four corners");

    // Points in sample units: small integers, so every predicate is exact and cheap.
    std::vector<std::pair<Point, uint32_t>> points;
    points.reserve(total);
    for (uint32_t k = 0; k < nb; ++k) points.emplace_back(Point(border.chain[k].x, border.chain[k].y), k);
    for (uint32_t k = 0; k < interior.samples.size(); ++k)
        points.emplace_back(Point(interior.samples[k].x, interior.samples[k].y), nb + k);

    Cdt cdt;
    cdt.insert(points.begin(), points.end());  // spatially sorted bulk insertion
    assert(cdt.number_of_vertices() == total && "triangulate(): duplicate input points");

    // Constrain the border. Consecutive chain points are neighbours on the convex hull, so each
    // segment is already an edge; the constraint pins it against later insertions.
    std::vector<Cdt::Vertex_handle> handle(nb);
    for (auto v = cdt.finite_vertices_begin(); v != cdt.finite_vertices_end(); ++v)
        if (v->info() < nb) handle[v->info()] = v;
    for (uint32_t k = 0; k < nb; ++k) cdt.insert_constraint(handle[k], handle[(k + 1) % nb]);

    out.clear();
    out.border_vertex_count = nb;
    out.positions.resize(total);
    for (uint32_t k = 0; k < total; ++k) {
        const glm::ivec2 s = k < nb ? border.chain[k] : interior.samples[k - nb];
        out.positions[k] = glm::vec3(g.local_coord(s.x), g.height(s.x, s.y), g.local_coord(s.y));
    }

    std::vector<std::array<uint32_t, 3>> tris;
    tris.reserve(cdt.number_of_faces());
    for (auto f = cdt.finite_faces_begin(); f != cdt.finite_faces_end(); ++f) {
        // CGAL faces are counter-clockwise in (x, z); seen from above (y up) that is
        // clockwise, so swap two corners to make front faces point up.
        std::array<uint32_t, 3> t = {f->vertex(0)->info(), f->vertex(2)->info(), f->vertex(1)->info()};
        std::rotate(t.begin(), std::min_element(t.begin(), t.end()), t.end());
        tris.push_back(t);
    }
    std::sort(tris.begin(), tris.end());
    out.indices.reserve(tris.size() * 3);
    for (const auto& t : tris) out.indices.insert(out.indices.end(), t.begin(), t.end());

    if (report) {
        report->checked = options.check_validity;
        report->valid = options.check_validity ? cdt.is_valid() : false;
    }
}

} // namespace patchwork
