// One of the two files that include CGAL (DESIGN.md §3; the other is greedy_mesher.cpp).
#include "tile/triangulate.hpp"

#include "tile/cgal_cdt.hpp"
#include "core/scratch_vector.hpp"

#include <algorithm>
#include <array>
#include <cassert>
#include <map>

namespace patchwork {

using cgal::Cdt;
using cgal::Point;

void triangulate(BuildContext& ctx, const HeightGrid& g, const BorderPoints& border,
                 const PointSet& interior, TileMesh& out, const TriangulateOptions& options,
                 TriangulationReport* report, std::span<const GridSegment> constraints) {
    ScopedStageTimer timer(ctx, Stage::Mesh);
    const uint32_t nb = static_cast<uint32_t>(border.chain.size());
    assert(nb >= 4 && "triangulate(): the border chain must hold at least the four corners");

    // Every vertex once: the chain, the interior points, then constraint ends not yet present.
    ScratchVector<glm::ivec2> samples(border.chain.begin(), border.chain.end());
    samples.insert(samples.end(), interior.samples.begin(), interior.samples.end());
    std::map<std::pair<int, int>, uint32_t> index_of;
    for (uint32_t k = 0; k < samples.size(); ++k) index_of.emplace(std::pair(samples[k].x, samples[k].y), k);
    ScratchVector<std::pair<uint32_t, uint32_t>> constrained;
    for (const GridSegment& s : constraints) {
        uint32_t ends[2];
        for (int e = 0; e < 2; ++e) {
            const glm::ivec2 p = e ? s.b : s.a;
            auto [it, fresh] = index_of.emplace(std::pair(p.x, p.y), static_cast<uint32_t>(samples.size()));
            if (fresh) samples.push_back(p);
            ends[e] = it->second;
        }
        constrained.emplace_back(ends[0], ends[1]);
    }
    const uint32_t total = static_cast<uint32_t>(samples.size());

    // Points in sample units: small integers, so every predicate is exact and cheap.
    ScratchVector<std::pair<Point, uint32_t>> points;
    points.reserve(total);
    for (uint32_t k = 0; k < total; ++k) points.emplace_back(Point(samples[k].x, samples[k].y), k);

    Cdt cdt;
    cdt.insert(points.begin(), points.end());  // spatially sorted bulk insertion
    assert(cdt.number_of_vertices() == total && "triangulate(): duplicate input points");

    // Constrain the border. Consecutive chain points are neighbours on the convex hull, so each
    // segment is already an edge; the constraint pins it against later insertions.
    ScratchVector<Cdt::Vertex_handle> handle(total);
    for (auto v = cdt.finite_vertices_begin(); v != cdt.finite_vertices_end(); ++v) handle[v->info()] = v;
    for (uint32_t k = 0; k < nb; ++k) cdt.constrain(handle[k], handle[(k + 1) % nb]);
    for (const auto& [a, b] : constrained) cdt.insert_constraint(handle[a], handle[b]);

    out.clear();
    out.border_vertex_count = nb;
    out.border_coarse_heights = border.coarse_heights;
    out.positions.resize(total);
    for (uint32_t k = 0; k < total; ++k) {
        const glm::ivec2 s = samples[k];
        out.positions[k] = glm::vec3(g.local_coord(s.x), g.height(s.x, s.y), g.local_coord(s.y));
    }

    ScratchVector<std::array<uint32_t, 3>> tris;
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
