#include "patchwork/tile_glb.hpp"

#include "scene/glb_builder.hpp"

#include "patchwork/error.hpp"

#include <glm/geometric.hpp>

#include <algorithm>
#include <cmath>
#include <optional>

namespace patchwork {

namespace {

// The skirt of `terrain`: for each triangle edge on the tile's border (both ends on the same
// side of the square), a quad from the edge down to `depth` below it (not below `floor`),
// facing outwards, in the colour of the triangle it hangs from.
TileMesh skirt(const TileMesh& terrain, double size_m, double depth, double floor) {
    TileMesh s;
    const float eps = static_cast<float>(size_m * 1e-6);
    const float edge = static_cast<float>(size_m);
    // A bit per side each vertex lies on: x = 0, x = size, z = 0, z = size; once a vertex, not
    // twice an edge.
    std::vector<uint8_t> sides(terrain.positions.size(), 0);
    for (size_t v = 0; v < sides.size(); ++v) {
        const glm::vec3& p = terrain.positions[v];
        sides[v] = static_cast<uint8_t>((std::abs(p.x) <= eps ? 1 : 0) | (std::abs(p.x - edge) <= eps ? 2 : 0) |
                                        (std::abs(p.z) <= eps ? 4 : 0) | (std::abs(p.z - edge) <= eps ? 8 : 0));
    }
    for (size_t t = 0; t < terrain.triangle_count(); ++t)
        for (int k = 0; k < 3; ++k) {
            const uint32_t ia = terrain.indices[3 * t + k], ib = terrain.indices[3 * t + (k + 1) % 3];
            if ((sides[ia] & sides[ib]) == 0) continue;
            const glm::vec3 a = terrain.positions[ia];
            const glm::vec3 b = terrain.positions[ib];
            // Seen from above the triangle lies left of a->b (counter-clockwise), so the
            // outward wall is (a, b', b) and (a, a', b') with ' the lowered copy.
            const glm::vec3 ad(a.x, static_cast<float>(std::max(static_cast<double>(a.y) - depth, floor)), a.z);
            const glm::vec3 bd(b.x, static_cast<float>(std::max(static_cast<double>(b.y) - depth, floor)), b.z);
            if (ad.y >= a.y && bd.y >= b.y) continue;  // already at the floor
            const uint32_t base = static_cast<uint32_t>(s.positions.size());
            s.positions.insert(s.positions.end(), {a, b, ad, bd});
            s.indices.insert(s.indices.end(), {base, base + 3, base + 1, base, base + 2, base + 3});
            const glm::vec3 out = glm::normalize(glm::cross(glm::vec3(0, -1, 0), b - a));
            s.face_normals.insert(s.face_normals.end(), {out, out});
            s.face_colors.insert(s.face_colors.end(), {terrain.face_colors[t], terrain.face_colors[t]});
        }
    return s;
}

// The tile's quantization grid: x and z in steps of size_m / 32768 from its corner (a border
// at 0 or 32768 steps, so neighbours of one level meet on the same steps), y from the floor of
// the world's heights in the smallest power-of-two multiple of that step that spans them in
// 65,536 steps. A function of the level and the world alone.
glb::PositionGrid tile_grid(const Tile& tile, const TileGlbOptions& o) {
    if (!(std::isfinite(o.height_min_m) && std::isfinite(o.height_max_m) && o.height_min_m < o.height_max_m))
        throw Error("a meshopt tile needs the world's height range for its quantization grid");
    const double step = tile.size_m / 32768.0;
    double step_y = step, floor_y = 0.0;
    for (;;) {
        floor_y = std::floor(o.height_min_m / step_y) * step_y;
        if ((o.height_max_m - floor_y) / step_y <= 65535.0) break;
        step_y *= 2.0;
    }
    return {glm::dvec3(0.0, floor_y, 0.0), glm::dvec3(step, step_y, step)};
}

} // namespace

std::vector<uint8_t> tile_glb(const Tile& tile, const TileGlbOptions& options, TileGlbSummary* summary) {
    using namespace glb;
    VertexFormat format;
    format.unorm16_colors = true;  // 20 bytes a vertex instead of 36: served many times a second
    format.meshopt = options.compression == TileCompression::Meshopt;
    GlbBuilder b(format);
    const std::optional<PositionGrid> grid = format.meshopt ? std::optional(tile_grid(tile, options)) : std::nullopt;
    tinygltf::Scene scene;
    const std::vector<double> corner = {static_cast<double>(tile.key.x) * tile.size_m, 0.0,
                                        static_cast<double>(tile.key.z) * tile.size_m};
    const int ground = b.material("terrain", 0.95), water = b.material("water", 0.15);
    bool instanced = false;
    size_t instances = 0;

    // Every node at the tile's corner (added to a quantized mesh's dequantization).
    const auto add = [&](int node_index) {
        if (node_index < 0) return;
        std::vector<double>& t = b.model().nodes[static_cast<size_t>(node_index)].translation;
        if (t.empty()) t = corner;
        else
            for (size_t c = 0; c < 3; ++c) t[c] += corner[c];
        scene.nodes.push_back(node_index);
    };
    const TileMesh skirts = options.skirt_depth_m > 0.0 ? skirt(tile.terrain, tile.size_m, options.skirt_depth_m, options.skirt_floor_m)
                                                        : TileMesh{};
    for (auto [name, part, mat] : {std::tuple("terrain", &tile.terrain, ground), std::tuple("water", &tile.water, water)}) {
        std::vector<MeshPart> placed{{part, glm::dvec3(0.0)}};
        if (part == &tile.terrain && !skirts.positions.empty()) placed.push_back({&skirts, glm::dvec3(0.0)});
        add(b.mesh_node(name, placed, mat, grid ? &*grid : nullptr));
    }
    for (int k = 0; k < static_cast<int>(ModelKind::Cloud); ++k) {
        const ModelKind kind = static_cast<ModelKind>(k);
        InstanceArrays arrays;
        for (const Instance& i : tile.objects.items)
            if (i.kind == kind) arrays.add(i, glm::dvec3(0.0));
        const int node = b.instanced_node(kind, arrays, ground);
        if (node < 0) continue;
        add(node);
        instanced = true;
        instances += arrays.count();
    }

    tinygltf::Model& m = b.model();
    m.scenes.push_back(scene);
    m.defaultScene = 0;
    if (instanced) m.extensionsUsed = {"EXT_mesh_gpu_instancing"};
    m.buffers[0].name = "tile";
    if (summary) *summary = {b.triangles(), instances};
    return b.bytes();
}

} // namespace patchwork
