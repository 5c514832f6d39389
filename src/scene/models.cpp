#include "patchwork/models.hpp"

#include "patchwork/hash.hpp"
#include "tile/face_normal.hpp"

#include <array>
#include <cmath>

namespace patchwork {

namespace {

class MeshBuilder {
public:
    void triangle(glm::vec3 a, glm::vec3 b, glm::vec3 c, glm::u8vec3 color) {
        const auto base = static_cast<uint32_t>(m_.positions.size());
        m_.positions.insert(m_.positions.end(), {a, b, c});
        m_.indices.insert(m_.indices.end(), {base, base + 1, base + 2});
        m_.face_normals.push_back(face_normal(a, b, c));
        m_.face_colors.push_back(color);
    }
    // A convex solid given as a point list and triangles on it, outward counter-clockwise.
    template <size_t N, size_t T>
    void solid(const std::array<glm::vec3, N>& p, const std::array<std::array<int, 3>, T>& tris, glm::vec3 scale,
               glm::vec3 offset, glm::u8vec3 color) {
        for (const auto& t : tris) triangle(p[t[0]] * scale + offset, p[t[1]] * scale + offset, p[t[2]] * scale + offset, color);
    }
    TileMesh take() { return std::move(m_); }

private:
    TileMesh m_;
};

// The regular icosahedron (unit circumradius), faces outward counter-clockwise.
constexpr double kPhi = 1.6180339887498948482;
const std::array<glm::vec3, 12>& icosahedron_points() {
    static const std::array<glm::vec3, 12> p = [] {
        const float s = static_cast<float>(1.0 / std::sqrt(1.0 + kPhi * kPhi)), l = static_cast<float>(kPhi) * s;
        return std::array<glm::vec3, 12>{{{-s, l, 0}, {s, l, 0}, {-s, -l, 0}, {s, -l, 0}, {0, -s, l}, {0, s, l},
                                          {0, -s, -l}, {0, s, -l}, {l, 0, -s}, {l, 0, s}, {-l, 0, -s}, {-l, 0, s}}};
    }();
    return p;
}
constexpr std::array<std::array<int, 3>, 20> kIcosahedron = {{
    {0, 11, 5}, {0, 5, 1}, {0, 1, 7}, {0, 7, 10}, {0, 10, 11}, {1, 5, 9}, {5, 11, 4}, {11, 10, 2}, {10, 7, 6}, {7, 1, 8},
    {3, 9, 4}, {3, 4, 2}, {3, 2, 6}, {3, 6, 8}, {3, 8, 9}, {4, 9, 5}, {2, 4, 11}, {6, 2, 10}, {8, 6, 7}, {9, 8, 1},
}};

// An icosahedron with each corner pushed in or out a little (by hash), so crowns and fleece look
// lumpy rather than geometric.
std::array<glm::vec3, 12> lumpy_icosahedron(uint64_t seed, float amount) {
    std::array<glm::vec3, 12> p = icosahedron_points();
    for (size_t k = 0; k < p.size(); ++k)
        p[k] *= static_cast<float>(1.0 + amount * (hash_to_unit(hash_coords(seed, HashPurpose::Hedgerow, static_cast<int64_t>(k), 77)) - 0.5));
    return p;
}

// A hexagonal prism (radius r0 at the bottom, r1 at the top; r1 = 0 makes a cone) from y0 to y1.
void prism(MeshBuilder& b, float r0, float r1, float y0, float y1, glm::vec3 at, glm::u8vec3 color) {
    const float c = 0.5f, s = static_cast<float>(std::sqrt(3.0) / 2.0);
    const glm::vec2 ring[6] = {{1, 0}, {c, s}, {-c, s}, {-1, 0}, {-c, -s}, {c, -s}};
    for (int k = 0; k < 6; ++k) {
        const glm::vec2 u = ring[k], v = ring[(k + 1) % 6];
        const glm::vec3 a0 = at + glm::vec3(u.x * r0, y0, u.y * r0), b0 = at + glm::vec3(v.x * r0, y0, v.y * r0);
        const glm::vec3 a1 = at + glm::vec3(u.x * r1, y1, u.y * r1), b1 = at + glm::vec3(v.x * r1, y1, v.y * r1);
        // Outward: seen from outside, a0 → a1 → b0 turns counter-clockwise for this ring order.
        b.triangle(a0, a1, b0, color);
        if (r1 > 0.0f) b.triangle(b0, a1, b1, color);
        b.triangle(at + glm::vec3(0, y0, 0), a0, b0, color);  // bottom cap (faces down)
        if (r1 > 0.0f) b.triangle(at + glm::vec3(0, y1, 0), b1, a1, color);  // top cap
    }
}

constexpr glm::u8vec3 kBark{96, 70, 46};
constexpr glm::u8vec3 kLeaf{64, 128, 48};
constexpr glm::u8vec3 kHedge{52, 104, 40};
constexpr glm::u8vec3 kNeedle{34, 84, 52};
constexpr glm::u8vec3 kFleece{238, 234, 222};
constexpr glm::u8vec3 kFace{58, 52, 50};

TileMesh sheep() {
    MeshBuilder b;
    b.solid(lumpy_icosahedron(1, 0.35f), kIcosahedron, {0.62f, 0.42f, 0.40f}, {0.0f, 0.78f, 0.0f}, kFleece);  // body
    b.solid(lumpy_icosahedron(2, 0.2f), kIcosahedron, {0.2f, 0.17f, 0.15f}, {0.66f, 0.98f, 0.0f}, kFace);     // head
    for (int leg = 0; leg < 4; ++leg) {
        const float x = leg < 2 ? 0.32f : -0.32f, z = leg % 2 ? 0.16f : -0.16f;
        prism(b, 0.06f, 0.06f, 0.0f, 0.5f, {x, 0.0f, z}, kFace);
    }
    return b.take();
}

// A trunk (radius r, height h) under a lumpy round crown (half-extents `crown`, centre at
// crown_y), for round trees and hedgerow bushes.
struct Broadleaf {
    float trunk_radius, trunk_height;
    glm::vec3 crown;
    float crown_y, lumpiness;
    uint64_t shape;
    glm::u8vec3 leaf;
};

TileMesh broadleaf(const Broadleaf& t) {
    MeshBuilder b;
    prism(b, t.trunk_radius, 0.72f * t.trunk_radius, 0.0f, t.trunk_height, {0, 0, 0}, kBark);
    b.solid(lumpy_icosahedron(t.shape, t.lumpiness), kIcosahedron, t.crown, {0.0f, t.crown_y, 0.0f}, t.leaf);
    return b.take();
}

TileMesh conifer() {
    MeshBuilder b;
    prism(b, 0.22f, 0.16f, 0.0f, 1.2f, {0, 0, 0}, kBark);
    prism(b, 1.9f, 0.0f, 1.0f, 4.2f, {0, 0, 0}, kNeedle);
    prism(b, 1.5f, 0.0f, 2.8f, 5.6f, {0, 0, 0}, kNeedle);
    prism(b, 1.05f, 0.0f, 4.4f, 7.0f, {0, 0, 0}, kNeedle);
    return b.take();
}


} // namespace

TileMesh make_model(ModelKind kind) {
    switch (kind) {
    case ModelKind::Sheep: return sheep();
    case ModelKind::RoundTree: return broadleaf({0.28f, 2.2f, {2.3f, 2.0f, 2.3f}, 3.6f, 0.3f, 3, kLeaf});
    case ModelKind::Conifer: return conifer();
    case ModelKind::HedgerowTree: return broadleaf({0.16f, 0.9f, {1.7f, 1.4f, 1.7f}, 1.9f, 0.4f, 4, kHedge});
    case ModelKind::Cloud:  // each cloud has its own shape: make_cloud (cloud_model.hpp)
    case ModelKind::Count: break;
    }
    return {};
}

} // namespace patchwork
