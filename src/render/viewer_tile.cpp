#include "render/viewer_tile.hpp"

#include "patchwork/cloud_model.hpp"
#include "patchwork/scene_file.hpp"

#include <algorithm>
#include <cmath>

namespace patchwork {

namespace {

uint32_t pack_normal(const glm::vec3& n) {
    const auto q = [](float v) { return static_cast<uint32_t>(static_cast<int32_t>(std::lround(std::clamp(v, -1.0f, 1.0f) * 511.0f))) & 0x3ffu; };
    return q(n.x) | q(n.y) << 10 | q(n.z) << 20;
}

template <class T>
size_t capacity_bytes(const std::vector<T>& v) {
    return v.capacity() * sizeof(T);
}

size_t held_bytes_of(const TileMesh& m) {
    return capacity_bytes(m.positions) + capacity_bytes(m.indices) + capacity_bytes(m.face_normals) + capacity_bytes(m.face_colors) +
           capacity_bytes(m.vertex_colors) + capacity_bytes(m.border_coarse_heights);
}

} // namespace

std::vector<PackedVertex> pack_flat_vertices(const TileMesh& m) {
    std::vector<PackedVertex> v;
    v.reserve(m.triangle_count() * 3);
    for (size_t t = 0; t < m.triangle_count(); ++t) {
        const uint32_t n = pack_normal(m.face_normals[t]);
        const bool smooth = m.vertex_colors.size() == m.positions.size();
        for (int c = 0; c < 3; ++c) {
            const uint32_t i = m.indices[3 * t + c];
            const glm::vec3& p = m.positions[i];
            const glm::u8vec3 k = smooth ? m.vertex_colors[i] : m.face_colors[t];
            v.push_back({p.x, p.y, p.z, n, k.r, k.g, k.b, 255});
        }
    }
    return v;
}

size_t ViewerTile::bytes() const {
    size_t n = (terrain.size() + water.size()) * sizeof(PackedVertex);
    for (const auto& i : instances) n += i.size() * sizeof(float);
    return n;
}

size_t ViewerTile::held_bytes() const {
    size_t n = capacity_bytes(terrain) + capacity_bytes(water) + capacity_bytes(tile.objects.items);
    for (const auto& i : instances) n += capacity_bytes(i);
    return n + held_bytes_of(tile.terrain) + held_bytes_of(tile.water);
}

ViewerTile pack_viewer_tile(Tile tile) {
    ViewerTile vt;
    vt.tile = std::move(tile);
    vt.terrain = pack_flat_vertices(vt.tile.terrain);
    vt.water = pack_flat_vertices(vt.tile.water);
    for (const Instance& i : vt.tile.objects.items) {
        const glm::quat q = instance_rotation(i);
        if (i.kind == ModelKind::Cloud) continue;  // the sky draws them
        vt.instances[static_cast<size_t>(i.kind)].insert(vt.instances[static_cast<size_t>(i.kind)].end(),
                                                         {i.position.x, i.position.y, i.position.z, i.scale, q.x, q.y, q.z, q.w});
    }
    return vt;
}

} // namespace patchwork
