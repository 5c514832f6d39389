#include "patchwork/tile.hpp"

#include "patchwork/hash.hpp"
#include "tile/face_normal.hpp"
#include "patchwork/world_params.hpp"

#include "patchwork/error.hpp"

#include <algorithm>
#include <bit>
#include <cassert>
#include <cmath>
#include <string>
#include <cstring>

namespace patchwork {

namespace {

static_assert(sizeof(glm::vec3) == 12 && sizeof(glm::u8vec3) == 3, "the encodings copy these arrays as packed scalars");

// The two forms share one writer and one reader. The compact form (the cache's) is the canonical
// layout with a flags byte after each mesh's counts, saying what it leaves out because the
// decoder recomputes it bit for bit (the normals: 36% of a tile's bytes, and the part zstd cannot
// shrink) and what it narrows (indices).
enum class Form { Canonical, Compact };
constexpr uint8_t kDerivedNormals = 1;  // every face normal is face_normal() of its triangle: not stored
constexpr uint8_t kShortIndices = 2;    // at most 65536 vertices: indices as 16 bits
constexpr uint32_t kCanonicalMagic = 0x31545750u;  // "PWT1"
constexpr uint32_t kCompactMagic = 0x31435750u;    // "PWC1"

// The generator's normals are face_normal() of the stored float corners (shade, lod_stitch);
// a tile made any other way keeps its own (and one whose indices leave its vertices is stored
// as it is, for the decoder to refuse).
bool normals_are_derived(const TileMesh& m) {
    if (m.face_normals.size() != m.triangle_count()) return false;
    for (uint32_t i : m.indices)
        if (i >= m.positions.size()) return false;
    for (size_t t = 0; t < m.triangle_count(); ++t) {
        const glm::vec3 n = face_normal(m.positions[m.indices[3 * t]], m.positions[m.indices[3 * t + 1]], m.positions[m.indices[3 * t + 2]]);
        if (std::memcmp(&n, &m.face_normals[t], sizeof n) != 0) return false;
    }
    return true;
}

// Little-endian scalars. Arrays are copied whole on a little-endian host (the encodings' byte
// order): byte by byte, a tile's 46 KB took 0.08 ms, a third of bake's work per tile.
class Encoder {
public:
    Encoder(Form form, size_t expected) : form_(form) { out_.resize(expected); }
    void u8(uint8_t v) { *room(1) = v; }
    void u32(uint32_t v) { words(&v, 1); }
    void u64(uint64_t v) { u32(static_cast<uint32_t>(v)), u32(static_cast<uint32_t>(v >> 32)); }
    void f32(float v) { words(&v, 1); }
    void f64(double v) { u64(std::bit_cast<uint64_t>(v)); }
    void mesh(const TileMesh& m) {
        assert(m.border_coarse_heights.size() == m.border_vertex_count && "Encoder: one coarse height per border vertex");
        u32(static_cast<uint32_t>(m.positions.size()));
        u32(static_cast<uint32_t>(m.triangle_count()));
        u32(m.border_vertex_count);
        uint8_t flags = 0;
        if (form_ == Form::Compact) {
            if (normals_are_derived(m)) flags |= kDerivedNormals;
            if (m.positions.size() <= 65536) flags |= kShortIndices;
            u8(flags);
        }
        words(m.positions.data(), 3 * m.positions.size());
        if (flags & kShortIndices) {
            uint8_t* p = room(2 * m.indices.size());
            for (uint32_t i : m.indices) *p++ = static_cast<uint8_t>(i), *p++ = static_cast<uint8_t>(i >> 8);
        } else {
            words(m.indices.data(), m.indices.size());
        }
        if (!(flags & kDerivedNormals)) words(m.face_normals.data(), 3 * m.face_normals.size());
        bytes(m.face_colors.data(), 3 * m.face_colors.size());
        words(m.border_coarse_heights.data(), m.border_coarse_heights.size());
        u32(static_cast<uint32_t>(m.vertex_colors.size()));
        bytes(m.vertex_colors.data(), 3 * m.vertex_colors.size());
    }
    std::vector<uint8_t> finish() {
        out_.resize(at_);
        return std::move(out_);
    }

private:
    uint8_t* room(size_t n) {
        if (n > out_.size() - at_) out_.resize(std::max(2 * out_.size(), at_ + n));
        uint8_t* p = out_.data() + at_;
        at_ += n;
        return p;
    }
    void bytes(const void* p, size_t n) {
        if (n) std::memcpy(room(n), p, n);
    }
    // `n` 4-byte scalars (uint32_t or float) from `p`.
    void words(const void* p, size_t n) {
        if constexpr (std::endian::native == std::endian::little) {
            bytes(p, 4 * n);
        } else {
            uint8_t* d = room(4 * n);
            const auto* s = static_cast<const uint8_t*>(p);
            for (size_t k = 0; k < n; ++k, s += 4)
                for (int b = 0; b < 4; ++b) *d++ = s[3 - b];
        }
    }
    Form form_;
    std::vector<uint8_t> out_;
    size_t at_ = 0;
};

class Decoder {
public:
    Decoder(Form form, std::span<const uint8_t> in) : form_(form), in_(in) {}
    uint8_t u8() { return *take(1); }
    uint32_t u32() {
        uint32_t v;
        words(&v, 1);
        return v;
    }
    uint64_t u64() {
        const uint64_t lo = u32();
        return lo | static_cast<uint64_t>(u32()) << 32;
    }
    float f32() { return std::bit_cast<float>(u32()); }
    double f64() { return std::bit_cast<double>(u64()); }
    void mesh(TileMesh& m) {
        const uint32_t nv = u32(), nt = u32(), nb = u32();
        const uint8_t flags = form_ == Form::Compact ? u8() : 0;
        if (flags & ~(kDerivedNormals | kShortIndices)) fail("unknown mesh flags");
        if ((flags & kShortIndices) && nv > 65536) fail("16-bit indices for more than 65536 vertices");
        // Refuse counts the buffer cannot hold before allocating anything: each vertex takes 12
        // bytes, each triangle its indices, normal (unless derived) and colour.
        const uint64_t per_triangle = ((flags & kShortIndices) ? 6 : 12) + ((flags & kDerivedNormals) ? 0 : 12) + 3;
        if (static_cast<uint64_t>(nv) * 12 + static_cast<uint64_t>(nt) * per_triangle + static_cast<uint64_t>(nb) * 4 > left())
            fail("mesh sizes exceed the data");
        if (nb > nv) fail("border count exceeds the vertices");
        m.clear();
        m.border_vertex_count = nb;
        m.positions.resize(nv);
        words(m.positions.data(), 3 * static_cast<size_t>(nv));
        for (const glm::vec3& p : m.positions)
            if (!std::isfinite(p.x) || !std::isfinite(p.y) || !std::isfinite(p.z)) fail("a vertex position is not finite");
        m.indices.resize(static_cast<size_t>(nt) * 3);
        if (flags & kShortIndices) {
            const uint8_t* p = take(2 * m.indices.size());
            for (uint32_t& i : m.indices) i = p[0] | static_cast<uint32_t>(p[1]) << 8, p += 2;
        } else {
            words(m.indices.data(), m.indices.size());
        }
        for (uint32_t i : m.indices)
            if (i >= nv) fail("vertex index out of range");
        m.face_normals.resize(nt);
        if (flags & kDerivedNormals) {
            for (size_t t = 0; t < nt; ++t)
                m.face_normals[t] = face_normal(m.positions[m.indices[3 * t]], m.positions[m.indices[3 * t + 1]], m.positions[m.indices[3 * t + 2]]);
        } else {
            words(m.face_normals.data(), 3 * static_cast<size_t>(nt));
        }
        m.face_colors.resize(nt);
        bytes(m.face_colors.data(), 3 * static_cast<size_t>(nt));
        m.border_coarse_heights.resize(nb);
        words(m.border_coarse_heights.data(), nb);
        const uint32_t nc = u32();
        if (nc != 0 && nc != nv) fail("vertex colour count is neither 0 nor the vertex count");
        m.vertex_colors.resize(nc);
        bytes(m.vertex_colors.data(), 3 * static_cast<size_t>(nc));
    }
    size_t left() const { return in_.size() - at_; }
    [[noreturn]] static void fail(const std::string& why) { throw Error("corrupt tile encoding: " + why); }

private:
    const uint8_t* take(size_t n) {
        if (n > left()) fail("truncated");
        const uint8_t* p = in_.data() + at_;
        at_ += n;
        return p;
    }
    void bytes(void* dst, size_t n) {
        if (n) std::memcpy(dst, take(n), n);
    }
    void words(void* dst, size_t n) {
        if constexpr (std::endian::native == std::endian::little) {
            bytes(dst, 4 * n);
        } else {
            const uint8_t* s = take(4 * n);
            auto* d = static_cast<uint8_t*>(dst);
            for (size_t k = 0; k < n; ++k, d += 4)
                for (int b = 0; b < 4; ++b) d[3 - b] = *s++;
        }
    }
    Form form_;
    std::span<const uint8_t> in_;
    size_t at_ = 0;
};

Tile decode(Form form, std::span<const uint8_t> bytes) {
    Decoder d(form, bytes);
    if (d.u32() != (form == Form::Compact ? kCompactMagic : kCanonicalMagic)) Decoder::fail("bad magic");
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

std::vector<uint8_t> encode(Form form, const Tile& tile) {
    const auto bytes_of = [](const TileMesh& m) { return m.positions.size() * 12 + m.triangle_count() * 27 + m.border_vertex_count * 4 + m.vertex_colors.size() * 3 + 16; };
    Encoder e(form, 44 + bytes_of(tile.terrain) + bytes_of(tile.water) + tile.objects.items.size() * 37);
    e.u32(form == Form::Compact ? kCompactMagic : kCanonicalMagic);
    e.u32(kGeneratorVersion);
    e.u32(static_cast<uint32_t>(tile.key.level));
    e.u64(static_cast<uint64_t>(tile.key.x));
    e.u64(static_cast<uint64_t>(tile.key.z));
    e.f64(tile.size_m);
    e.mesh(tile.terrain);
    e.mesh(tile.water);
    e.u32(static_cast<uint32_t>(tile.objects.items.size()));
    for (const Instance& i : tile.objects.items) {
        e.u8(static_cast<uint8_t>(i.kind));
        e.f32(i.position.x), e.f32(i.position.y), e.f32(i.position.z);
        e.f32(i.up.x), e.f32(i.up.y), e.f32(i.up.z);
        e.f32(i.yaw), e.f32(i.scale);
        e.u32(i.variant);
    }
    return e.finish();
}

} // namespace

Tile Tile::from_canonical(std::span<const uint8_t> bytes) { return decode(Form::Canonical, bytes); }
Tile Tile::from_compact(std::span<const uint8_t> bytes) { return decode(Form::Compact, bytes); }
std::vector<uint8_t> Tile::canonical_encoding() const { return encode(Form::Canonical, *this); }
std::vector<uint8_t> Tile::compact_encoding() const { return encode(Form::Compact, *this); }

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

uint64_t Tile::content_hash() const {
    const std::vector<uint8_t> bytes = canonical_encoding();
    return hash_bytes(bytes.data(), bytes.size());
}

} // namespace patchwork
