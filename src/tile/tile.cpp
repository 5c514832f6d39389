#include "patchwork/tile.hpp"

#include "patchwork/hash.hpp"
#include "patchwork/world_params.hpp"

#include "patchwork/error.hpp"

#include <bit>
#include <cassert>
#include <cmath>
#include <string>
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
        assert(m.border_coarse_heights.size() == m.border_vertex_count && "Encoder: one coarse height per border vertex");
        for (float h : m.border_coarse_heights) f32(h);
        u32(static_cast<uint32_t>(m.vertex_colors.size()));
        for (const auto& c : m.vertex_colors) u8(c.r), u8(c.g), u8(c.b);
    }

private:
    std::vector<uint8_t>& out_;
};

class Decoder {
public:
    explicit Decoder(std::span<const uint8_t> in) : in_(in) {}
    uint8_t u8() { need(1); return in_[at_++]; }
    uint32_t u32() {
        need(4);
        uint32_t v = 0;
        for (int k = 0; k < 4; ++k) v |= static_cast<uint32_t>(in_[at_ + k]) << (8 * k);
        at_ += 4;
        return v;
    }
    uint64_t u64() {
        need(8);
        uint64_t v = 0;
        for (int k = 0; k < 8; ++k) v |= static_cast<uint64_t>(in_[at_ + k]) << (8 * k);
        at_ += 8;
        return v;
    }
    float f32() { return std::bit_cast<float>(u32()); }
    double f64() { return std::bit_cast<double>(u64()); }
    void mesh(TileMesh& m) {
        const uint32_t nv = u32(), nt = u32(), nb = u32();
        // Each vertex takes 12 bytes and each triangle 12 + 12 + 3: refuse counts the buffer
        // cannot hold before allocating anything.
        if (static_cast<uint64_t>(nv) * 12 + static_cast<uint64_t>(nt) * 27 + static_cast<uint64_t>(nb) * 4 > in_.size() - at_)
            fail("mesh sizes exceed the data");
        if (nb > nv) fail("border count exceeds the vertices");
        m.clear();
        m.border_vertex_count = nb;
        m.positions.resize(nv);
        for (auto& p : m.positions) {
            p.x = f32(), p.y = f32(), p.z = f32();
            if (!std::isfinite(p.x) || !std::isfinite(p.y) || !std::isfinite(p.z)) fail("a vertex position is not finite");
        }
        m.indices.resize(static_cast<size_t>(nt) * 3);
        for (auto& i : m.indices) {
            i = u32();
            if (i >= nv) fail("vertex index out of range");
        }
        m.face_normals.resize(nt);
        for (auto& n : m.face_normals) n.x = f32(), n.y = f32(), n.z = f32();
        m.face_colors.resize(nt);
        for (auto& c : m.face_colors) c.r = u8(), c.g = u8(), c.b = u8();
        m.border_coarse_heights.resize(nb);
        for (float& h : m.border_coarse_heights) h = f32();
        const uint32_t nc = u32();
        if (nc != 0 && nc != nv) fail("vertex colour count is neither 0 nor the vertex count");
        m.vertex_colors.resize(nc);
        for (auto& c : m.vertex_colors) c.r = u8(), c.g = u8(), c.b = u8();
    }
    size_t left() const { return in_.size() - at_; }
    [[noreturn]] static void fail(const std::string& why) { throw Error("corrupt tile encoding: " + why); }

private:
    void need(size_t n) const {
        if (n > in_.size() - at_) fail("truncated");
    }
    std::span<const uint8_t> in_;
    size_t at_ = 0;
};

} // namespace

Tile Tile::from_canonical(std::span<const uint8_t> bytes) {
    Decoder d(bytes);
    if (d.u32() != 0x31545750u) Decoder::fail("bad magic");
    if (d.u32() != kGeneratorVersion) Decoder::fail("made by another generator version");
    Tile t;
    const uint32_t level = d.u32();
    if (level > static_cast<uint32_t>(kMaxLevel)) Decoder::fail("level " + std::to_string(level) + " above the maximum " + std::to_string(kMaxLevel));
    t.key.level = static_cast<int>(level);
    t.key.x = static_cast<int64_t>(d.u64());
    t.key.z = static_cast<int64_t>(d.u64());
    if (const int64_t limit = max_tile_coord(t.key.level); t.key.x < -limit || t.key.x > limit || t.key.z < -limit || t.key.z > limit)
        Decoder::fail("tile coordinates outside the world");
    t.size_m = d.f64();
    if (!(t.size_m > 0.0 && t.size_m <= 1e9)) Decoder::fail("tile size is not a positive length");
    d.mesh(t.terrain);
    d.mesh(t.water);
    const uint32_t n = d.u32();
    if (static_cast<uint64_t>(n) * 37 > d.left()) Decoder::fail("object count exceeds the data");
    t.objects.items.resize(n);
    for (Instance& i : t.objects.items) {
        const uint8_t kind = d.u8();
        if (kind >= static_cast<uint8_t>(ModelKind::Count)) Decoder::fail("unknown object kind");
        i.kind = static_cast<ModelKind>(kind);
        i.position.x = d.f32(), i.position.y = d.f32(), i.position.z = d.f32();
        i.up.x = d.f32(), i.up.y = d.f32(), i.up.z = d.f32();
        i.yaw = d.f32(), i.scale = d.f32();
        i.variant = d.u32();
    }
    if (d.left() != 0) Decoder::fail("trailing bytes");
    t.count_contents();
    return t;
}

void Tile::count_contents() {
    stats.vertices = static_cast<uint32_t>(terrain.positions.size());
    stats.triangles = static_cast<uint32_t>(terrain.triangle_count());
    stats.border_vertices = terrain.border_vertex_count;
    stats.water_triangles = static_cast<uint32_t>(water.triangle_count());
    stats.hedgerow_trees = objects.count(ModelKind::HedgerowTree);
    stats.trees = objects.count(ModelKind::RoundTree) + objects.count(ModelKind::Conifer);
    stats.sheep = objects.count(ModelKind::Sheep);
    stats.clouds = objects.count(ModelKind::Cloud);
}

std::vector<uint8_t> Tile::canonical_encoding() const {
    std::vector<uint8_t> out;
    out.reserve(64 + terrain.positions.size() * 12 + terrain.indices.size() * 4 +
                terrain.triangle_count() * 15 + water.positions.size() * 12 + water.indices.size() * 8);
    Encoder e(out);
    e.u32(0x31545750u);  // "PWT1"
    e.u32(kGeneratorVersion);
    e.u32(static_cast<uint32_t>(key.level));
    e.u64(static_cast<uint64_t>(key.x));
    e.u64(static_cast<uint64_t>(key.z));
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
