// Levels of detail in the generator (DESIGN.md §8): level-L tiles keep the determinism, seam
// and error contracts of level 0, their borders nest, fields and water look the same at every
// level.
#include "patchwork/error.hpp"
#include "patchwork/region.hpp"
#include "patchwork/tile_codec.hpp"
#include "tile/border.hpp"
#include "world/field_map.hpp"

#include "support/test_support.hpp"
#include "support/watertight.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <bit>
#include <map>
#include <set>

using namespace patchwork;
using test::add_mesh;
using test::defects;
using test::Defects;
using test::Surface;

TEST(Levels, SameLevelNeighboursAreWatertightAtEveryLevel) {
    const WorldParams p = test::small_world(5);
    for (int level : {1, 3, 6, 10, 12}) {
        for (int64_t base : {int64_t{0}, (int64_t{1} << (31 - std::min(level, 31))) - 1}) {
            std::vector<TileKey> keys;
            for (int64_t z = 0; z < 3; ++z)
                for (int64_t x = 0; x < 3; ++x) keys.push_back({level, base + x, base + z});
            const std::vector<Tile> tiles = build_tiles(p, keys, 0);
            Surface s;
            const TileCoord ref{base << level, base << level};
            for (const Tile& t : tiles) add_mesh(s, p, t.key, t.terrain, ref);
            const Defects d = defects(s, 3.0 * p.tile.size_m * static_cast<double>(int64_t{1} << level));
            EXPECT_EQ(d.open_inside, 0) << "level " << level << " base " << base;
            EXPECT_EQ(d.doubled, 0) << "level " << level;
            EXPECT_EQ(d.height_conflicts, 0) << "level " << level;
        }
    }
}

TEST(Levels, CoarseBorderVerticesAreASubsetOfTheFineOnes) {
    const WorldParams p = WorldParams{};
    for (int level : {0, 1, 4}) {
        const TileKey fine{level, 2, -2};  // its bottom and left sides lie on the parent's lines
        const TileKey coarse = fine.parent();
        const std::vector<Tile> t = build_tiles(p, std::vector<TileKey>{fine, coarse}, 1);
        const double Sf = t[0].size_m;
        // The fine tile's bottom side (z = 0) lies on the coarse tile's bottom side, at x offset
        // (fine.x - 2 coarse.x) Sf.
        const double off = static_cast<double>(fine.x - 2 * coarse.x) * Sf;
        std::set<double> fine_x, coarse_x;
        for (uint32_t b = 0; b < t[0].terrain.border_vertex_count; ++b)
            if (t[0].terrain.positions[b].z == 0.0f) fine_x.insert(off + t[0].terrain.positions[b].x);
        for (uint32_t b = 0; b < t[1].terrain.border_vertex_count; ++b) {
            const glm::vec3& v = t[1].terrain.positions[b];
            if (v.z == 0.0f && v.x >= off && v.x <= off + Sf) {
                EXPECT_TRUE(fine_x.count(v.x)) << "level " << level << ": coarse vertex at x = " << v.x << " missing on the fine side";
            }
            if (v.z == 0.0f && v.x >= off && v.x <= off + Sf) coarse_x.insert(v.x);
        }
        EXPECT_GE(coarse_x.size(), 2u);
    }
}

TEST(Levels, TheCoarserEdgeCacheMatchesWholeNamesAndForgetsTheLeastRecentlyUsed) {
    CoarserEdgeCache cache;
    const auto edge = [](int k) { return EdgeVertices{{0, k, 256}, {1.0f, static_cast<float>(k), 2.0f}}; };
    const size_t n = CoarserEdgeCache::kCapacity;
    for (size_t k = 0; k < n; ++k) cache.store(1, 2, static_cast<int64_t>(k) * 1024, -2048, true, edge(static_cast<int>(k)));
    for (size_t k = 0; k < n; ++k) {
        const EdgeVertices* e = cache.find(1, 2, static_cast<int64_t>(k) * 1024, -2048, true);
        ASSERT_NE(e, nullptr) << k;
        EXPECT_EQ(e->positions, edge(static_cast<int>(k)).positions);
        EXPECT_EQ(e->heights, edge(static_cast<int>(k)).heights);
    }
    // Every part of the name counts: terrain, level, start, line, direction.
    EXPECT_EQ(cache.find(2, 2, 0, -2048, true), nullptr);
    EXPECT_EQ(cache.find(1, 3, 0, -2048, true), nullptr);
    EXPECT_EQ(cache.find(1, 2, 1, -2048, true), nullptr);
    EXPECT_EQ(cache.find(1, 2, 0, 2048, true), nullptr);
    EXPECT_EQ(cache.find(1, 2, 0, -2048, false), nullptr);
    // Full: touching the first entry makes the second the least recently used, which goes.
    ASSERT_NE(cache.find(1, 2, 0, -2048, true), nullptr);
    cache.store(1, 2, 0, -2048, false, edge(7));
    EXPECT_NE(cache.find(1, 2, 0, -2048, true), nullptr);
    EXPECT_EQ(cache.find(1, 2, 1024, -2048, true), nullptr);
    ASSERT_NE(cache.find(1, 2, 0, -2048, false), nullptr);
    EXPECT_EQ(cache.find(1, 2, 0, -2048, false)->positions, edge(7).positions);
    cache.clear();
    EXPECT_EQ(cache.find(1, 2, 0, -2048, true), nullptr);
    EXPECT_EQ(cache.find(1, 2, 0, -2048, false), nullptr);
}

TEST(Levels, ErrorBoundHoldsAtEveryLevel) {
    const WorldParams p;
    const Terrain terrain(p);
    for (int level = 0; level <= kMaxLevel; level += 2) {
        BuildContext ctx;
        const Tile t = build_tile(terrain, TileKey{level, 1, -1}, ctx, TileBuildOptions{.measure_error = true});
        const double bound = terrain.mesh_max_error_m(level);
        EXPECT_DOUBLE_EQ(t.stats.max_error_bound_m, bound);
        if (!t.stats.budget_reached) {
            EXPECT_LE(t.stats.max_error_m, bound * (1 + 1e-9)) << "level " << level;
        }
        EXPECT_DOUBLE_EQ(t.size_m, p.tile.size_m * static_cast<double>(int64_t{1} << level));
    }
    // The bound grows by lod.error_growth per level.
    EXPECT_DOUBLE_EQ(terrain.mesh_max_error_m(3), terrain.mesh_max_error_m(0) * 8.0);
}

TEST(Levels, LevelTilesAreBitIdenticalOnAnyThreadCountAndRoundTrip) {
    const WorldParams p;
    std::vector<TileKey> keys;
    for (int level : {1, 2, 5, 9}) keys.push_back({level, 1, -2}), keys.push_back({level, -(int64_t{1} << (31 - level)), 3});
    const std::vector<Tile> one = build_tiles(p, keys, 1), two = build_tiles(p, keys, 2);
    for (size_t k = 0; k < keys.size(); ++k) {
        EXPECT_EQ(one[k].content_hash(), two[k].content_hash()) << describe(keys[k]);
        EXPECT_EQ(decode_tile(encode_tile(one[k])).canonical_encoding(), one[k].canonical_encoding());
        EXPECT_EQ(one[k].key, keys[k]);
        EXPECT_EQ(one[k].objects.items.size(), 0u) << "objects are left out above level 0";
    }
}

// The level-0 bug this replaced: triangles inside a farmland field that were steeper or higher
// than the farmland rule kept the grass colour, so yellow fields showed green wedges.
TEST(Levels, AFarmlandFieldIsOneColourOutToItsBoundaryAtEveryCrispLevel) {
    WorldParams p;
    p.seed = 4;
    const Terrain terrain(p);
    const FieldMap map(terrain);
    size_t checked = 0;
    for (const TileKey key : {TileKey{0, 1, 1}, TileKey{0, 2, 2}, TileKey{0, 3, 1}, TileKey{1, 0, 0}, TileKey{2, 0, 0}}) {
        BuildContext ctx;
        const Tile t = build_tile(terrain, key, ctx);
        const double spacing = t.size_m / static_cast<double>(p.tile.samples - 1), step = static_cast<double>(key.span());
        const int64_t ix0 = key.x * key.span() * (p.tile.samples - 1), iz0 = key.z * key.span() * (p.tile.samples - 1);
        for (size_t k = 0; k < t.terrain.triangle_count(); ++k) {
            const glm::vec3& a = t.terrain.positions[t.terrain.indices[3 * k]];
            const glm::vec3& b = t.terrain.positions[t.terrain.indices[3 * k + 1]];
            const glm::vec3& c = t.terrain.positions[t.terrain.indices[3 * k + 2]];
            if ((static_cast<double>(a.y) + b.y + c.y) / 3.0 < p.water.level_m || t.terrain.face_normals[k].y <= 0.0f) continue;
            const double xs = (static_cast<double>(a.x) + b.x + c.x) / 3.0 / spacing * step;
            const double zs = (static_cast<double>(a.z) + b.z + c.z) / 3.0 / spacing * step;
            const FieldId f = map.field_at({ix0 + static_cast<int64_t>(std::floor(xs)), iz0 + static_cast<int64_t>(std::floor(zs)),
                                            xs - std::floor(xs), zs - std::floor(zs)});
            if (!map.is_farmland(f)) continue;
            ++checked;
            EXPECT_EQ(t.terrain.face_colors[k], map.crop_color(f)) << describe(key) << " triangle " << k;
        }
    }
    EXPECT_GT(checked, 500u);
}

// The water's depth tint is per vertex, from the depth at that corner sample: water seen from
// the air shades smoothly instead of showing its cells as a grid.
TEST(Levels, WaterTintIsTheSameAtEveryCornerSharedByQuadsAndTiles) {
    const WorldParams p;
    std::vector<TileKey> keys;
    for (int64_t z = 0; z < 3; ++z)
        for (int64_t x = 0; x < 3; ++x) keys.push_back({0, 3 + x, 1 + z});  // a coast near the origin
    const std::vector<Tile> tiles = build_tiles(p, keys, 0);
    std::map<std::pair<double, double>, glm::u8vec3> tint;
    size_t shared = 0, quads = 0;
    for (const Tile& t : tiles) {
        ASSERT_EQ(t.water.vertex_colors.size(), t.water.positions.size());
        quads += t.water.positions.size() / 4;
        for (size_t k = 0; k < t.water.positions.size(); ++k) {
            const glm::vec3& v = t.water.positions[k];
            const std::pair<double, double> at{static_cast<double>(t.key.x) * t.size_m + v.x, static_cast<double>(t.key.z) * t.size_m + v.z};
            auto [it, fresh] = tint.try_emplace(at, t.water.vertex_colors[k]);
            if (!fresh) {
                ++shared;
                EXPECT_EQ(it->second, t.water.vertex_colors[k]) << "at " << at.first << ", " << at.second;
            }
        }
    }
    EXPECT_GT(quads, 50u) << "the region should hold water";
    EXPECT_GT(shared, quads);
}

TEST(Levels, BadLevelsAreRefused) {
    BuildContext ctx;
    EXPECT_THROW(build_tile(WorldParams{}, TileKey{-1, 0, 0}, ctx), Error);
    EXPECT_THROW(build_tile(WorldParams{}, TileKey{kMaxLevel + 1, 0, 0}, ctx), Error);
}
