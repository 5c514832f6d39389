#include "tile/terrain_stages.hpp"

#include "tile/adaptive_mesh.hpp"

namespace patchwork {

void TerrainStages::run(BuildContext& ctx, const Terrain& terrain, const FieldMap& map, TileKey key, bool check_validity) {
    const WorldParams& params = terrain.params();
    sample_heights(ctx, terrain, key, terrain_scratch, grid);
    build_tile_fields(ctx, map, grid, fields_scratch, fields);
    select_border(ctx, terrain, map, grid, fields, border_scratch, border);
    report = {};
    if (params.sampling.mode == SamplingMode::Adaptive) {
        GreedyMeshOptions opt;
        opt.max_error = terrain.mesh_max_error_m(key.level);
        opt.max_triangles = static_cast<uint64_t>(params.sampling.max_triangles);
        opt.check_validity = check_validity;
        budget_reached = mesh_adaptive(ctx, grid, border, fields.segments, opt, mesher, greedy, mesh);
        report.checked = check_validity;
        report.valid = greedy.valid;
    } else {
        budget_reached = false;
        compute_normals(ctx, grid);
        select_interior_points(ctx, params, grid, sampling, points);
        TriangulateOptions opt;
        opt.check_validity = check_validity;
        triangulate(ctx, grid, border, points, mesh, opt, &report, fields.segments);
    }
}

} // namespace patchwork
