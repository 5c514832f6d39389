// Seams (DESIGN.md §2): a block of independently built tiles is one watertight surface.
#include "patchwork/region.hpp"

#include "support/test_support.hpp"
#include "support/watertight.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <bit>
#include <cmath>
#include <set>
#include <tuple>

using namespace patchwork;

namespace {

// Every interior edge of the block is used once in each direction (exactly two triangles,
// consistently oriented); an edge without a twin lies on the block's outline.
void expect_watertight_block(const WorldParams& params, int64_t x0, int64_t z0) {
    const TileRegion region{x0, x0 + 2, z0, z0 + 2};
    const std::vector<Tile> tiles = build_tiles(params, region.coords(), 0);
    test::Surface s;
    for (const Tile& t : tiles) test::add_mesh(s, params, t.key, t.terrain, {x0, z0});
    const test::Defects d = test::defects(s, 3.0 * params.tile.size_m);
    EXPECT_EQ(d.height_conflicts, 0) << "shared vertices must have bit-identical heights";
    EXPECT_EQ(d.doubled, 0) << "an edge is used twice in the same direction";
    EXPECT_EQ(d.open_inside, 0) << "open edges inside the block: a crack";
    EXPECT_EQ(d.folded_outline, 0);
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
    p.sampling.mode = SamplingMode::Paper;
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
