// Determinism (DESIGN.md §2): a tile depends on (params, version, coord) and nothing else.
#include "patchwork/build_tile.hpp"
#include "patchwork/region.hpp"

#include "support/test_support.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <thread>

using namespace patchwork;

namespace {

std::vector<uint64_t> hashes(const std::vector<Tile>& tiles) {
    std::vector<uint64_t> h;
    for (const Tile& t : tiles) h.push_back(t.content_hash());
    return h;
}

} // namespace

TEST(Determinism, OneThreadAllThreadsAndReverseOrderGiveTheSameHashes) {
    const WorldParams params;  // the default world
    const std::vector<TileCoord> coords = TileRegion{-2, 1, -1, 1}.coords();
    const std::vector<uint64_t> one = hashes(build_tiles(params, coords, 1));
    const std::vector<uint64_t> all = hashes(build_tiles(params, coords, 0));
    std::vector<TileCoord> reversed(coords.rbegin(), coords.rend());
    std::vector<uint64_t> rev = hashes(build_tiles(params, reversed, 2));
    std::reverse(rev.begin(), rev.end());
    EXPECT_EQ(one, all);
    EXPECT_EQ(one, rev);
    // Distinct tiles really differ (the hash is not constant).
    std::vector<uint64_t> sorted = one;
    std::sort(sorted.begin(), sorted.end());
    EXPECT_EQ(std::unique(sorted.begin(), sorted.end()), sorted.end());
}

TEST(Determinism, TheSameTileTwiceInOneProcessIsIdentical) {
    const WorldParams params;
    BuildContext ctx;
    const Tile a = build_tile(params, TileCoord{3, -4}, ctx);
    const Tile other = build_tile(params, TileCoord{9, 9}, ctx);  // scratch buffers now hold other data
    const Tile b = build_tile(params, TileCoord{3, -4}, ctx);
    EXPECT_EQ(a.canonical_encoding(), b.canonical_encoding());
    EXPECT_NE(a.content_hash(), other.content_hash());
}

TEST(Determinism, TheSeedAndEveryTileParameterChangeTheTile) {
    WorldParams p;
    BuildContext ctx;
    const uint64_t base = build_tile(p, TileCoord{0, 0}, ctx).content_hash();
    p.seed = 2;
    EXPECT_NE(build_tile(p, TileCoord{0, 0}, ctx).content_hash(), base);
    WorldParams q;
    q.sampling.max_error = 0.0005;
    EXPECT_NE(build_tile(q, TileCoord{0, 0}, ctx).content_hash(), base);
}

// Tiles share the coarser edges along their sides (border.hpp keeps those a thread computed),
// which must never make a tile depend on what was built before it. Reference: each tile alone on
// a thread of its own. Then the same tiles on this thread with one terrain, in row order and in
// reverse, with a second world's tiles interleaved: neighbours around the origin, whose sides lie
// on lines every coarser level shares, at levels 0, 1 and 3.
TEST(Determinism, ATileDoesNotDependOnTheTilesItsThreadBuiltBefore) {
    WorldParams other;
    other.seed = 7;
    std::vector<TileKey> keys;
    for (int level : {0, 1, 3})
        for (int64_t z = -1; z <= 1; ++z)
            for (int64_t x = -2; x <= 1; ++x) keys.push_back({level, x, z});
    const auto alone = [&](const WorldParams& params) {
        std::vector<uint64_t> h(keys.size());
        for (size_t k = 0; k < keys.size(); ++k)
            std::thread([&] {
                BuildContext ctx;
                h[k] = build_tile(params, keys[k], ctx).content_hash();
            }).join();
        return h;
    };
    const std::vector<uint64_t> ref = alone(WorldParams{}), ref_other = alone(other);
    ASSERT_NE(ref, ref_other);

    const Terrain terrain{WorldParams{}}, terrain_other{other};
    std::vector<uint64_t> forward(keys.size()), backward(keys.size()), forward_other(keys.size());
    for (size_t k = 0; k < keys.size(); ++k) {
        BuildContext ctx;
        forward[k] = build_tile(terrain, keys[k], ctx).content_hash();
        forward_other[k] = build_tile(terrain_other, keys[k], ctx).content_hash();
    }
    const Terrain again{WorldParams{}};
    for (size_t k = keys.size(); k-- > 0;) {
        BuildContext ctx;
        backward[k] = build_tile(again, keys[k], ctx).content_hash();
    }
    EXPECT_EQ(forward, ref);
    EXPECT_EQ(backward, ref);
    EXPECT_EQ(forward_other, ref_other);
}

// A caller's own TileScratch is the same contract: a tile built with a fresh scratch equals the
// same tile built with one that has just built other tiles, of another world and other levels,
// and a scratch moved to another owner keeps working.
TEST(Determinism, ATileDoesNotDependOnWhatItsScratchBuiltBefore) {
    WorldParams other;
    other.seed = 11;
    other.sampling.mode = SamplingMode::Paper;
    const Terrain terrain{WorldParams{}}, terrain_other{other};
    const std::vector<TileKey> keys = {{0, 0, 0}, {0, -6, -5}, {2, 1, -1}, {0, 3, 5}};
    std::vector<uint64_t> fresh;
    for (const TileKey& k : keys) {
        TileScratch scratch;
        BuildContext ctx;
        fresh.push_back(build_tile(terrain, k, ctx, scratch).content_hash());
    }
    TileScratch used;
    BuildContext ctx;
    for (const TileKey& k : keys) build_tile(terrain_other, k, ctx, used);
    for (size_t i = 0; i < keys.size(); ++i) {
        EXPECT_EQ(build_tile(terrain, keys[i], ctx, used).content_hash(), fresh[i]) << describe(keys[i]);
        build_tile(terrain_other, keys[(i + 1) % keys.size()], ctx, used);
    }
    TileScratch moved = std::move(used);
    EXPECT_EQ(build_tile(terrain, keys[0], ctx, moved).content_hash(), fresh[0]);
}
