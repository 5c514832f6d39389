#include "patchwork/viewer_tile.hpp"

#include "patchwork/cloud_model.hpp"
#include "patchwork/scene_file.hpp"

namespace patchwork {

std::vector<float> pack_flat_vertices(const TileMesh& m) {
    std::vector<float> v;
    v.reserve(m.triangle_count() * 27);
    for (size_t t = 0; t < m.triangle_count(); ++t)
        for (int c = 0; c < 3; ++c) {
            const glm::vec3& p = m.positions[m.indices[3 * t + c]];
            const glm::vec3& n = m.face_normals[t];
            const glm::u8vec3 k = m.face_colors[t];
            v.insert(v.end(), {p.x, p.y, p.z, n.x, n.y, n.z, k.r / 255.0f, k.g / 255.0f, k.b / 255.0f});
        }
    return v;
}

size_t ViewerTile::bytes() const {
    size_t n = terrain.size() + water.size();
    for (const auto& i : instances) n += i.size();
    for (const Cloud& c : clouds) n += c.vertices.size();
    return n * sizeof(float);
}

ViewerTile pack_viewer_tile(Tile tile) {
    ViewerTile vt;
    vt.tile = std::move(tile);
    vt.terrain = pack_flat_vertices(vt.tile.terrain);
    vt.water = pack_flat_vertices(vt.tile.water);
    for (const Instance& i : vt.tile.objects.items) {
        const glm::quat q = instance_rotation(i);
        if (i.kind == ModelKind::Cloud) {
            vt.clouds.push_back({pack_flat_vertices(make_cloud(i.variant)), i.position, glm::vec4(q.x, q.y, q.z, q.w), i.scale});
            continue;
        }
        vt.instances[static_cast<size_t>(i.kind)].insert(vt.instances[static_cast<size_t>(i.kind)].end(),
                                                         {i.position.x, i.position.y, i.position.z, i.scale, q.x, q.y, q.z, q.w});
    }
    return vt;
}

} // namespace patchwork
