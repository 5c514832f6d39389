// Seams (DESIGN.md §2): a block of independently built tiles is one watertight surface.
#include "patchwork/region.hpp"

#include "test_support.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <bit>
#include <cmath>
#include <map>
#include <set>
#include <tuple>

using namespace patchwork;

namespace {

// A vertex position in the block frame, exact: tile offsets are multiples of the tile size and
// local coordinates are floats, so the double sum is exact.
using Key = std::pair<double, double>;

void expect_watertight_block(const WorldParams& params, int64_t x0, int64_t z0) {
    const TileRegion region{x0, x0 + 2, z0, z0 + 2};
    const std::vector<Tile> tiles = build_tiles(params, region.coords(), 0);
    const double S = params.tile.size_m;

    std::map<Key, uint32_t> height_bits;
    std::map<std::pair<Key, Key>, int> directed;
    int height_conflicts = 0;
    for (const Tile& t : tiles) {
        const double ox = static_cast<double>(t.key.x - x0) * S, oz = static_cast<double>(t.key.z - z0) * S;
        std::vector<Key> keys;
        for (const auto& p : t.terrain.positions) {
            keys.emplace_back(ox + p.x, oz + p.z);
            auto [it, fresh] = height_bits.try_emplace(keys.back(), std::bit_cast<uint32_t>(p.y));
            if (!fresh && it->second != std::bit_cast<uint32_t>(p.y)) ++height_conflicts;
        }
        for (size_t k = 0; k < t.terrain.indices.size(); k += 3)
            for (int e = 0; e < 3; ++e)
                ++directed[{keys[t.terrain.indices[k + e]], keys[t.terrain.indices[k + (e + 1) % 3]]}];
    }
    EXPECT_EQ(height_conflicts, 0) << "shared vertices must have bit-identical heights";

    const double extent = 3.0 * S;
    auto on_outline = [&](const Key& a, const Key& b) {
        return (a.first == 0.0 && b.first == 0.0) || (a.first == extent && b.first == extent) ||
               (a.second == 0.0 && b.second == 0.0) || (a.second == extent && b.second == extent);
    };
    int bad_interior = 0, bad_boundary = 0, duplicated = 0;
    for (const auto& [edge, count] : directed) {
        if (count > 1) ++duplicated;
        const bool has_twin = directed.count({edge.second, edge.first}) > 0;
        // An interior edge is used once in each direction: exactly two triangles, consistently
        // oriented. A boundary edge (no twin) must lie on the block's outline.
        if (!has_twin && !on_outline(edge.first, edge.second)) ++bad_boundary;
        if (has_twin && on_outline(edge.first, edge.second)) ++bad_interior;
    }
    EXPECT_EQ(duplicated, 0) << "an edge is used twice in the same direction";
    EXPECT_EQ(bad_boundary, 0) << "open edges inside the block: a crack";
    EXPECT_EQ(bad_interior, 0);
}

// The vertices of tile a on its edge towards b, in b's frame, equal b's vertices on that edge.
void expect_shared_edge_identical(const Tile& a, const Tile& b, bool along_x) {
    const float S = static_cast<float>(a.size_m);
    std::set<std::tuple<uint32_t, uint32_t>> from_a, from_b;
    for (const auto& p : a.terrain.positions)
        if ((along_x ? p.x : p.z) == S) from_a.insert({std::bit_cast<uint32_t>(along_x ? p.z : p.x), std::bit_cast<uint32_t>(p.y)});
    for (const auto& p : b.terrain.positions)
        if ((along_x ? p.x : p.z) == 0.0f) from_b.insert({std::bit_cast<uint32_t>(along_x ? p.z : p.x), std::bit_cast<uint32_t>(p.y)});
    EXPECT_GE(from_a.size(), 2u);
    EXPECT_EQ(from_a, from_b);
}

void expect_neighbours_share_edges(const WorldParams& params, int64_t x, int64_t z) {
    const std::vector<TileCoord> coords = {{x, z}, {x + 1, z}, {x, z + 1}};
    const std::vector<Tile> t = build_tiles(params, coords, 1);
    expect_shared_edge_identical(t[0], t[1], true);
    expect_shared_edge_identical(t[0], t[2], false);
}

constexpr int64_t kFarX = (int64_t{1} << 31) - 2;
constexpr int64_t kFarZ = -(int64_t{1} << 31) + 1;

} // namespace

TEST(Seams, A3x3BlockAtTheOriginIsWatertight) { expect_watertight_block(WorldParams{}, -1, -1); }

TEST(Seams, A3x3BlockFarFromTheOriginIsWatertight) {
    expect_watertight_block(WorldParams{}, kFarX - 1, kFarZ - 1);
}

TEST(Seams, ThePaperSamplersBlocksAreWatertightToo) {
    WorldParams p;
    p.sampling.mode = "paper";
    expect_watertight_block(p, -1, -1);
    expect_neighbours_share_edges(p, 3, 3);
}

TEST(Seams, SmallWorldsOnSeveralSeedsAreWatertight) {
    for (int64_t seed : {1, 2, 3}) expect_watertight_block(test::small_world(seed), 4, -7);
}

TEST(Seams, NeighbouringTilesShareTheirBorderVerticesBitForBit) {
    expect_neighbours_share_edges(WorldParams{}, 0, 0);
    expect_neighbours_share_edges(WorldParams{}, -5, 12);
    expect_neighbours_share_edges(WorldParams{}, kFarX, kFarZ);
}

TEST(Seams, WaterQuadsOfNeighboursMeetOnTheEdge) {
    // Find a wet pair in the small world and check the water vertices on the shared edge.
    const WorldParams p = test::small_world();
    const std::vector<Tile> tiles = build_tiles(p, TileRegion{-8, 8, 0, 0}.coords(), 0);
    int pairs = 0;
    for (size_t k = 0; k + 1 < tiles.size(); ++k) {
        const Tile &a = tiles[k], &b = tiles[k + 1];
        std::set<std::pair<float, float>> ea, eb;
        for (const auto& v : a.water.positions)
            if (v.x == static_cast<float>(p.tile.size_m)) ea.insert({v.z, v.y});
        for (const auto& v : b.water.positions)
            if (v.x == 0.0f) eb.insert({v.z, v.y});
        if (ea.empty() || eb.empty()) continue;
        ++pairs;
        std::set<float> za, zb;
        for (const auto& v : ea) za.insert(v.first);
        for (const auto& v : eb) zb.insert(v.first);
        // Every water cell corner on the edge lies on the same cell boundaries in both tiles.
        std::set<float> all = za;
        all.insert(zb.begin(), zb.end());
        const float cell = static_cast<float>(p.tile.size_m / static_cast<double>(std::min<int64_t>(p.water.cells_per_tile, p.tile.samples - 1)));
        for (float z : all) EXPECT_NEAR(std::fmod(z, cell), 0.0f, 1e-3f);
    }
    EXPECT_GT(pairs, 0) << "the small world should have water somewhere along this row";
}
