// The tile codec (patchwork/tile_codec.hpp): the cache's stored form of a tile — versioned,
// zstd-compressed, checksummed — decodes to the same canonical bits, and damaged bytes are refused
// without being read past.
#include "patchwork/build_tile.hpp"
#include "patchwork/error.hpp"
#include "patchwork/tile_codec.hpp"

#include "support/test_support.hpp"

#include <gtest/gtest.h>
#include <xxhash.h>
#include <zstd.h>

#include <algorithm>
#include <cstring>

using namespace patchwork;

TEST(TileCodec, AStoredTileDecodesToTheSameTile) {
    BuildContext ctx;
    const Tile t = build_tile(WorldParams{}, TileCoord{0, 0}, ctx);
    const std::vector<uint8_t> bytes = encode_tile(t);
    EXPECT_LT(bytes.size(), t.canonical_encoding().size()) << "zstd should shrink a tile";
    const Tile back = decode_tile(bytes);
    EXPECT_EQ(back.canonical_encoding(), t.canonical_encoding());
    EXPECT_EQ(back.stats.sheep, t.stats.sheep);
}

// The cache's compact form leaves the normals out only where the decoder recomputes them bit
// for bit, and narrows indices only where they fit: a tile the generator made, a level tile with
// water, and a hand-made tile whose normals are its own and whose vertices do not fit 16 bits
// all come back with their canonical bits.
TEST(TileCodec, TheCompactFormGivesBackTheCanonicalBitsOfAnyTile) {
    BuildContext ctx;
    const Terrain world{WorldParams{}}, small{test::small_world()};
    size_t water = 0;
    for (const auto& [terrain, key] : {std::pair{&world, TileKey{0, 0, 0}}, {&world, TileKey{3, -1, 2}}, {&small, TileKey{0, 0, 0}}, {&small, TileKey{0, 1, 1}}}) {
        const Tile t = build_tile(*terrain, key, ctx);
        water += t.water.triangle_count();
        const std::vector<uint8_t> compact = t.compact_encoding();
        EXPECT_EQ(Tile::from_compact(compact).canonical_encoding(), t.canonical_encoding()) << describe(key);
        // The generator's normals are derived: none of their 12 bytes a triangle are stored.
        const size_t triangles = t.terrain.triangle_count() + t.water.triangle_count();
        EXPECT_LE(compact.size() + 12 * triangles, t.canonical_encoding().size()) << describe(key);
    }
    EXPECT_GT(water, 0u) << "one of the tiles has water";
    Tile made;
    made.size_m = 100.0;
    TileMesh& m = made.terrain;
    uint64_t state = 7;
    const auto next = [&] { return static_cast<float>((state = mix64(state + 0x9e3779b97f4a7c15ull)) >> 40) / 65536.0f; };
    for (uint32_t k = 0; k < 70000; ++k) m.positions.emplace_back(next(), next(), next());
    for (uint32_t t = 0; t < 30000; ++t) {
        for (uint32_t c = 0; c < 3; ++c) m.indices.push_back((t * 7 + c * 23339) % 70000);
        m.face_normals.emplace_back(0.0f, 1.0f, 0.0f);  // not the triangle's normal
        m.face_colors.emplace_back(static_cast<uint8_t>(t), 2, 3);
    }
    m.border_vertex_count = 3;
    m.border_coarse_heights = {1.0f, 2.0f, 3.0f};
    made.water.positions = {{0.0f, 1.0f, 0.0f}, {0.0f, 1.0f, 9.0f}, {9.0f, 1.0f, 9.0f}};
    made.water.indices = {0, 1, 2};
    made.water.face_normals = {{0.0f, 1.0f, 0.0f}};
    made.water.face_colors = {{10, 20, 30}};
    made.water.vertex_colors = {{1, 2, 3}, {4, 5, 6}, {7, 8, 9}};
    const std::vector<uint8_t> compact = made.compact_encoding();
    const Tile back = Tile::from_compact(compact);
    EXPECT_EQ(back.canonical_encoding(), made.canonical_encoding());
    EXPECT_EQ(back.terrain.indices[3 * 29999 + 2], made.terrain.indices[3 * 29999 + 2]) << "indices above 65535 survive";
}

// Rows written before the compact form (format 1: zstd of the canonical encoding) still decode,
// so that a cache baked then is read, not rebuilt.
TEST(TileCodec, RowsOfTheFirstFormatStillDecode) {
    BuildContext ctx;
    const Tile t = build_tile(WorldParams{}, TileCoord{1, 0}, ctx);
    const std::vector<uint8_t> raw = t.canonical_encoding();
    std::vector<uint8_t> row(kTileHeaderBytes + ZSTD_compressBound(raw.size()));
    const size_t n = ZSTD_compress(row.data() + kTileHeaderBytes, row.size() - kTileHeaderBytes, raw.data(), raw.size(), 1);
    ASSERT_FALSE(ZSTD_isError(n));
    row.resize(kTileHeaderBytes + n);
    const auto put = [&](size_t at, uint64_t v, int bytes) {
        for (int k = 0; k < bytes; ++k) row[at + k] = static_cast<uint8_t>(v >> (8 * k));
    };
    put(0, 0x43545750u, 4), put(4, kTileFormatCanonical, 4), put(8, kGeneratorVersion, 4), put(12, 0, 4);
    put(16, raw.size(), 8), put(24, n, 8), put(32, XXH3_64bits(row.data() + kTileHeaderBytes, n), 8);
    EXPECT_EQ(decode_tile(row).canonical_encoding(), raw);
    put(4, 3, 4);  // a format this build does not know
    try {
        decode_tile(row);
        FAIL() << "decoded a row of an unknown format";
    } catch (const Error& e) {
        EXPECT_NE(std::string(e.what()).find("format version 3"), std::string::npos) << e.what();
    }
}

TEST(TileCodec, TheDecoderRejectsDamagedBytesWithoutReadingPastThem) {
    BuildContext ctx;
    const std::vector<uint8_t> good = encode_tile(build_tile(test::small_world(), TileCoord{1, 1}, ctx));
    uint64_t state = 12345, rejected = 0;
    const auto next = [&] { return state = mix64(state + 0x9e3779b97f4a7c15ull); };
    for (int trial = 0; trial < 3000; ++trial) {
        std::vector<uint8_t> bad = good;
        switch (trial % 4) {
        case 0: bad[next() % bad.size()] ^= static_cast<uint8_t>(1u << (next() % 8)); break;  // one bit
        case 1: bad.resize(next() % bad.size()); break;                                          // truncated
        case 2: for (int k = 0; k < 8; ++k) bad[next() % bad.size()] = static_cast<uint8_t>(next()); break;
        case 3: bad.assign(next() % 200, 0); for (auto& b : bad) b = static_cast<uint8_t>(next()); break;  // noise
        }
        try {
            decode_tile(bad);
        } catch (const Error& e) {
            ++rejected;
            EXPECT_NE(std::string(e.what()).find("corrupt tile"), std::string::npos) << e.what();
        }
    }
    EXPECT_EQ(rejected, 3000u) << "every damaged row must be rejected";
    // The canonical decoder on its own, fed noise and cut-off encodings.
    const std::vector<uint8_t> raw = build_tile(test::small_world(), TileCoord{1, 1}, ctx).canonical_encoding();
    for (size_t cut = 0; cut < raw.size(); cut += 7) EXPECT_THROW(Tile::from_canonical(std::span(raw.data(), cut)), Error);
}
