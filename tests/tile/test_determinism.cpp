// Determinism (DESIGN.md §2): a tile depends on (params, version, coord) and nothing else.
#include "patchwork/build_tile.hpp"
#include "patchwork/error.hpp"
#include "patchwork/region.hpp"

#include "support/test_support.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <string>
#include <type_traits>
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

// Every parameter of the table (visit_params, the one list of them) is an input of tile content,
// and every world it makes is deterministic. For each parameter, values are tried in turn — half
// and twice its own, a twentieth of its range either way, its bounds — and the first that is
// valid and changes a probe tile counts; the probes (a 3×3 block of farmland and hills with
// clouds, a coast, a mountain, a level-2 tile, in the adaptive and the paper sampler's worlds)
// hold every kind of content some parameter decides. A parameter added to the table is covered
// here without a line of this test.
TEST(Determinism, EveryParameterOfTheTableChangesSomeTileAndEachWorldIsDeterministic) {
    std::vector<TileKey> probes = {{0, 3, 5}, {0, -6, -5}, {2, 0, 0}};
    for (int64_t z = -1; z <= 1; ++z)
        for (int64_t x = -1; x <= 1; ++x) probes.push_back({0, x, z});
    WorldParams paper;
    paper.sampling.mode = SamplingMode::Paper;
    const auto probe_hashes = [&](const WorldParams& p, int threads) { return hashes(build_tiles(p, probes, threads)); };
    const WorldParams worlds[2] = {WorldParams{}, paper};
    const std::vector<uint64_t> base[2] = {probe_hashes(worlds[0], 2), probe_hashes(worlds[1], 2)};
    ASSERT_NE(base[0], base[1]);

    int parameters = 0;
    std::vector<std::string> unchanged;
    WorldParams table;
    visit_params(table, [&](const ParamInfo& info, const auto& field) {
        using T = std::decay_t<decltype(field)>;
        ++parameters;
        // The values to try, as --set would give them.
        std::vector<std::string> values;
        if constexpr (std::is_enum_v<T>) {
            for (size_t k = 0; k < info.choices.size(); ++k) values.emplace_back(info.choices[k]);
        } else {
            const double v = static_cast<double>(field), step = (info.max - info.min) / 20.0;
            for (double c : {v * 0.5, v * 2.0, v + step, v - step, info.min, info.max}) {
                if (!(c >= info.min && c <= info.max) || c == v) continue;
                if constexpr (std::is_same_v<T, int64_t>) values.push_back(std::to_string(static_cast<int64_t>(c)));
                else values.push_back(std::to_string(c));
            }
        }
        bool changed = false;
        for (int w = 0; w < 2 && !changed; ++w)
            for (const std::string& value : values) {
                WorldParams p = worlds[w];
                apply_override(p, std::string(info.key) + "=" + value);
                try {
                    p.validate();
                } catch (const Error&) {
                    continue;  // outside a rule between parameters (water below mountains)
                }
                const std::vector<uint64_t> h = probe_hashes(p, 2);
                if (h == base[w]) continue;
                EXPECT_EQ(probe_hashes(p, 1), h) << info.key << " = " << value << ": another thread count, other tiles";
                changed = true;
                break;
            }
        if (!changed) unchanged.emplace_back(info.key);
    });
    EXPECT_GE(parameters, 49) << "the table holds 49 parameters; were they all visited?";
    EXPECT_TRUE(unchanged.empty()) << "parameters that change no probe tile: " << ::testing::PrintToString(unchanged);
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
