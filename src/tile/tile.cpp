#include "patchwork/tile.hpp"

#include "patchwork/hash.hpp"
#include "patchwork/world_params.hpp"

#include <bit>
#include <cstring>

namespace patchwork {

namespace {

class Encoder {
public:
    explicit Encoder(std::vector<uint8_t>& out) : out_(out) {}
    void u8(uint8_t v) { out_.push_back(v); }
    void u32(uint32_t v) {
        for (int k = 0; k < 4; ++k) out_.push_back(static_cast<uint8_t>(v >> (8 * k)));
    }
    void u64(uint64_t v) {
        for (int k = 0; k < 8; ++k) out_.push_back(static_cast<uint8_t>(v >> (8 * k)));
    }
    void f32(float v) { u32(std::bit_cast<uint32_t>(v)); }
    void f64(double v) { u64(std::bit_cast<uint64_t>(v)); }
    void mesh(const TileMesh& m) {
        u32(static_cast<uint32_t>(m.positions.size()));
        u32(static_cast<uint32_t>(m.triangle_count()));
        u32(m.border_vertex_count);
        for (const auto& p : m.positions) f32(p.x), f32(p.y), f32(p.z);
        for (uint32_t i : m.indices) u32(i);
        for (const auto& n : m.face_normals) f32(n.x), f32(n.y), f32(n.z);
        for (const auto& c : m.face_colors) u8(c.r), u8(c.g), u8(c.b);
    }

private:
    std::vector<uint8_t>& out_;
};

} // namespace

std::vector<uint8_t> Tile::canonical_encoding() const {
    std::vector<uint8_t> out;
    out.reserve(64 + terrain.positions.size() * 12 + terrain.indices.size() * 4 +
                terrain.triangle_count() * 15 + water.positions.size() * 12 + water.indices.size() * 8);
    Encoder e(out);
    e.u32(0x31545750u);  // "PWT1"
    e.u32(kGeneratorVersion);
    e.u64(static_cast<uint64_t>(coord.x));
    e.u64(static_cast<uint64_t>(coord.z));
    e.f64(size_m);
    e.mesh(terrain);
    e.mesh(water);
    e.u32(static_cast<uint32_t>(objects.items.size()));
    for (const Instance& i : objects.items) {
        e.u8(static_cast<uint8_t>(i.kind));
        e.f32(i.position.x), e.f32(i.position.y), e.f32(i.position.z);
        e.f32(i.up.x), e.f32(i.up.y), e.f32(i.up.z);
        e.f32(i.yaw), e.f32(i.scale);
        e.u32(i.variant);
    }
    return out;
}

uint64_t Tile::content_hash() const {
    const std::vector<uint8_t> bytes = canonical_encoding();
    return hash_bytes(bytes.data(), bytes.size());
}

} // namespace patchwork
