#include "tile/adaptive_mesh.hpp"

#include <algorithm>

namespace patchwork {

bool mesh_adaptive(BuildContext& ctx, const HeightGrid& g, const BorderPoints& border,
                   std::span<const GridSegment> constraints, const GreedyMeshOptions& options,
                   GreedyMeshScratch& scratch, GreedyMeshResult& r, TileMesh& out) {
    ScopedStageTimer timer(ctx, Stage::Mesh);
    greedy_mesh(g.tile_view(), border.chain, options, scratch, r, constraints);
    out.clear();
    out.border_vertex_count = static_cast<uint32_t>(border.chain.size());
    out.border_coarse_heights = border.coarse_heights;
    out.positions.reserve(r.vertices.size());
    for (const glm::ivec2& s : r.vertices)
        out.positions.emplace_back(g.local_coord(s.x), g.height(s.x, s.y), g.local_coord(s.y));
    // Counter-clockwise in (i, j) is clockwise seen from above (y up): swap two corners so that
    // front faces point up, then rotate back to start at the smallest index (order is kept).
    out.indices.resize(r.indices.size());
    for (size_t k = 0; k < r.indices.size(); k += 3) {
        out.indices[k] = r.indices[k];
        out.indices[k + 1] = r.indices[k + 2];
        out.indices[k + 2] = r.indices[k + 1];
    }
    return r.budget_reached;
}

} // namespace patchwork
