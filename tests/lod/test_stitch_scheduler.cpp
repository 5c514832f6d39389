// The stitch scheduler (lod/stitch_scheduler.hpp): each drawn tile's neighbourhood, the jobs a
// change of the drawn set starts and only those, and results that match what is drawn.
#include "lod/lod_stitch.hpp"
#include "lod/stitch_scheduler.hpp"
#include "patchwork/region.hpp"

#include "support/test_support.hpp"

#include <gtest/gtest.h>

#include <map>
#include <set>

using namespace patchwork;

namespace {

// A balanced drawn set: a level-1 tile with level-0 tiles around it (a 4×4 square of level-0
// tiles with the level-1 tile at (1, 1)..(2, 2) of it).
std::vector<TileKey> mixed_set() {
    std::vector<TileKey> keys{{1, 0, 0}};
    for (int64_t z = -1; z <= 2; ++z)
        for (int64_t x = -1; x <= 2; ++x)
            if (!(x >= 0 && x <= 1 && z >= 0 && z <= 1)) keys.push_back({0, x, z});
    return keys;
}

struct Tiles {
    WorldParams params = test::small_world();
    std::map<TileKey, std::shared_ptr<const Tile>> built;
    std::shared_ptr<const Tile> operator()(const TileKey& k) {
        auto& t = built[k];
        if (!t) {
            BuildContext ctx;
            t = std::make_shared<const Tile>(build_tile(params, k, ctx));
        }
        return t;
    }
};

// Every result the scheduler hands back, after its jobs have run, accepted.
std::map<TileKey, TileMesh> drain(StitchScheduler& s) {
    s.wait();
    std::map<TileKey, TileMesh> out;
    StitchedTerrain r;
    while (s.pop(r)) {
        EXPECT_TRUE(r.error.empty()) << r.error;
        out[r.key] = *std::static_pointer_cast<const TileMesh>(r.prepared);
        s.accept(r);
    }
    return out;
}

} // namespace

TEST(StitchScheduler, TouchingTilesAreTheDrawnNeighboursAlongEdgesAndAtCorners) {
    const std::vector<TileKey> keys = mixed_set();
    const std::set<TileKey> drawn(keys.begin(), keys.end());
    // The level-1 tile touches all twelve level-0 tiles of its ring.
    EXPECT_EQ(touching_tiles({1, 0, 0}, drawn).size(), 12u);
    // A corner tile of the ring touches its two ring neighbours and the level-1 tile at a corner.
    EXPECT_EQ(touching_tiles({0, -1, -1}, drawn), (std::vector<TileKey>{{0, -1, 0}, {0, 0, -1}, {1, 0, 0}}));
    // A side tile: its two ring neighbours along the side, the ring tile beyond the level-1
    // tile's corner, and the level-1 tile along its edge.
    EXPECT_EQ(touching_tiles({0, 0, -1}, drawn), (std::vector<TileKey>{{0, -1, -1}, {0, -1, 0}, {0, 1, -1}, {1, 0, 0}}));
}

// Each stitched result is the tile's mesh as stitch_terrain makes it for the whole drawn set; a
// change of the drawn set restitches exactly the tiles whose neighbourhood changed.
TEST(StitchScheduler, AChangeOfTheDrawnSetRestitchesOnlyTheTilesItTouches) {
    Tiles tiles;
    StitchScheduler s(tiles.params, [](TileMesh&& m) { return std::make_shared<const TileMesh>(std::move(m)); });
    std::vector<TileKey> drawn = mixed_set();
    s.update(drawn, std::ref(tiles));
    EXPECT_EQ(s.jobs_started(), drawn.size());
    std::map<TileKey, TileMesh> got = drain(s);
    EXPECT_EQ(got.size(), drawn.size());
    std::vector<const Tile*> all;
    for (const TileKey& k : drawn) all.push_back(tiles(k).get());
    const std::vector<TileMesh> whole = stitch_terrain(tiles.params, all);
    for (size_t k = 0; k < drawn.size(); ++k) {
        EXPECT_EQ(got[drawn[k]].positions, whole[k].positions) << describe(drawn[k]);
        EXPECT_EQ(got[drawn[k]].indices, whole[k].indices) << describe(drawn[k]);
    }
    // The same drawn set again: nothing to do.
    s.update(drawn, std::ref(tiles));
    EXPECT_EQ(s.jobs_started(), drawn.size());
    // The level-1 tile replaced by its four children: they are new, and every ring tile touched
    // the level-1 tile, so every ring tile is restitched too; nothing else exists here.
    std::vector<TileKey> finer(drawn.begin() + 1, drawn.end());
    for (int c = 0; c < 4; ++c) finer.push_back(TileKey{1, 0, 0}.child(c));
    const size_t before = s.jobs_started();
    s.update(finer, std::ref(tiles));
    EXPECT_EQ(s.jobs_started() - before, finer.size());
    // One corner tile dropped from a large set restitches only its three neighbours.
    got = drain(s);
    std::vector<TileKey> fewer;
    for (const TileKey& k : finer)
        if (!(k == TileKey{0, -1, -1})) fewer.push_back(k);
    const size_t mid = s.jobs_started();
    s.update(fewer, std::ref(tiles));
    EXPECT_EQ(s.jobs_started() - mid, 3u) << "the neighbours of (-1, -1): (-1, 0), (0, -1), (0, 0)";
    drain(s);
}

// A result made for a neighbourhood that changed while it ran is not handed back; the job for
// the new one is.
TEST(StitchScheduler, AResultForAnOldNeighbourhoodIsDropped) {
    Tiles tiles;
    StitchScheduler s(tiles.params, [](TileMesh&& m) { return std::make_shared<const TileMesh>(std::move(m)); });
    const std::vector<TileKey> drawn = mixed_set();
    s.update(drawn, std::ref(tiles));
    std::vector<TileKey> fewer(drawn.begin(), drawn.end() - 1);  // one ring tile gone before any result was taken
    s.update(fewer, std::ref(tiles));
    const std::map<TileKey, TileMesh> got = drain(s);
    EXPECT_EQ(got.size(), fewer.size());
    for (const TileKey& k : fewer) {
        ASSERT_NE(s.neighbourhood(k), nullptr);
        EXPECT_TRUE(got.count(k)) << describe(k);
    }
    EXPECT_FALSE(got.count(drawn.back())) << "a tile no longer drawn";
}
