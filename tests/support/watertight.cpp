#include "support/watertight.hpp"

#include <glm/geometric.hpp>

#include <array>
#include <bit>
#include <vector>

namespace patchwork::test {

void add_mesh(Surface& s, const WorldParams& p, TileKey key, const TileMesh& m, TileCoord origin) {
    const double size = p.tile.size_m;
    const double ox = static_cast<double>(key.x * key.span() - origin.x) * size;
    const double oz = static_cast<double>(key.z * key.span() - origin.z) * size;
    std::vector<Surface::Point> points;
    points.reserve(m.positions.size());
    for (const auto& v : m.positions) {
        points.emplace_back(ox + v.x, oz + v.z);
        auto [it, fresh] = s.height_bits.try_emplace(points.back(), std::bit_cast<uint32_t>(v.y));
        if (!fresh && it->second != std::bit_cast<uint32_t>(v.y)) ++s.height_conflicts;
    }
    for (size_t k = 0; k < m.indices.size(); k += 3)
        for (int e = 0; e < 3; ++e) ++s.directed[{points[m.indices[k + e]], points[m.indices[k + (e + 1) % 3]]}];
}

Defects defects(const Surface& s, double extent) {
    Defects d;
    d.height_conflicts = s.height_conflicts;
    const auto on_outline = [&](const Surface::Point& a, const Surface::Point& b) {
        return (a.first == 0.0 && b.first == 0.0) || (a.first == extent && b.first == extent) ||
               (a.second == 0.0 && b.second == 0.0) || (a.second == extent && b.second == extent);
    };
    for (const auto& [edge, count] : s.directed) {
        if (count > 1) ++d.doubled;
        const bool twin = s.directed.count({edge.second, edge.first}) > 0;
        const bool outline = on_outline(edge.first, edge.second);
        if (!twin && !outline) ++d.open_inside;
        if (twin && outline) ++d.folded_outline;
    }
    return d;
}

double signed_volume(const TileMesh& m) {
    double v = 0.0;
    for (size_t k = 0; k < m.indices.size(); k += 3) {
        const glm::dvec3 a(m.positions[m.indices[k]]), b(m.positions[m.indices[k + 1]]), c(m.positions[m.indices[k + 2]]);
        v += glm::dot(a, glm::cross(b, c)) / 6.0;
    }
    return v;
}

int open_edges(const TileMesh& m) {
    using P = std::array<uint32_t, 3>;
    const auto key = [&](uint32_t i) {
        const glm::vec3& p = m.positions[i];
        return P{std::bit_cast<uint32_t>(p.x), std::bit_cast<uint32_t>(p.y), std::bit_cast<uint32_t>(p.z)};
    };
    std::map<std::pair<P, P>, int> directed;
    for (size_t k = 0; k < m.indices.size(); k += 3)
        for (int e = 0; e < 3; ++e) {
            const P a = key(m.indices[k + e]), b = key(m.indices[k + (e + 1) % 3]);
            if (a != b) ++directed[{a, b}];
        }
    int open = 0;
    for (const auto& [e, n] : directed) open += directed.count({e.second, e.first}) ? 0 : n;
    return open;
}

} // namespace patchwork::test
