// Stitching (lod/lod_stitch.hpp): a balanced mixed-level selection, stitched for drawing, is
// one watertight surface near the origin and near tile 2^31, with either sampler; the same tiles
// unstitched are not.
#include "lod/lod_stitch.hpp"
#include "patchwork/region.hpp"

#include "support/test_support.hpp"
#include "support/watertight.hpp"

#include <gtest/gtest.h>

#include <algorithm>

using namespace patchwork;

namespace {

using test::add_mesh;
using test::defects;
using test::Defects;
using test::Surface;

// A balanced mixed-level selection of a square: one level-2 tile at `base`, a ring of level-1
// tiles around it, a ring of level-0 tiles around those. Returns the keys and the level-0 tile
// at the outline's lower corner; the outline is 12 level-0 tiles across.
std::vector<TileKey> rings(TileCoord base2, TileCoord& corner) {
    std::vector<TileKey> keys{{2, base2.x, base2.z}};
    const int64_t x1 = 2 * base2.x, z1 = 2 * base2.z;  // the level-2 tile's first level-1 tile
    for (int64_t z = z1 - 1; z <= z1 + 2; ++z)
        for (int64_t x = x1 - 1; x <= x1 + 2; ++x)
            if (!(x >= x1 && x <= x1 + 1 && z >= z1 && z <= z1 + 1)) keys.push_back({1, x, z});
    const int64_t x0 = 2 * (x1 - 1), z0 = 2 * (z1 - 1);  // the level-1 ring's first level-0 tile
    for (int64_t z = z0 - 2; z <= z0 + 9; ++z)
        for (int64_t x = x0 - 2; x <= x0 + 9; ++x)
            if (!(x >= x0 && x <= x0 + 7 && z >= z0 && z <= z0 + 7)) keys.push_back({0, x, z});
    corner = {x0 - 2, z0 - 2};
    return keys;
}

void expect_stitched_selection_watertight(const WorldParams& p, TileCoord base2) {
    TileCoord corner;
    const std::vector<TileKey> keys = rings(base2, corner);
    const std::vector<Tile> tiles = build_tiles(p, keys, 0);
    std::vector<const Tile*> ptrs;
    for (const Tile& t : tiles) ptrs.push_back(&t);
    StitchReport report;
    const std::vector<TileMesh> drawn = stitch_terrain(p, ptrs, &report);
    Surface s;
    for (size_t k = 0; k < tiles.size(); ++k) add_mesh(s, p, tiles[k].key, drawn[k], corner);
    const Defects d = defects(s, 12.0 * p.tile.size_m);
    EXPECT_EQ(d.open_inside, 0) << "open edges inside the selection: a crack or a T-junction";
    EXPECT_EQ(d.doubled, 0) << "an edge used twice in one direction: overlapping triangles";
    EXPECT_EQ(d.height_conflicts, 0) << "a shared vertex with two heights";
    EXPECT_EQ(report.unbalanced, 0u);
    EXPECT_GT(report.vertices_lowered, 0u);
    EXPECT_GT(report.vertices_inserted, 0u);

    // The same tiles unstitched do crack: the test above can fail.
    Surface raw;
    for (const Tile& t : tiles) add_mesh(raw, p, t.key, t.terrain, corner);
    EXPECT_GT(defects(raw, 12.0 * p.tile.size_m).open_inside, 0);
}

} // namespace

TEST(Stitch, MixedLevelSelectionIsWatertightNearTheOrigin) {
    expect_stitched_selection_watertight(test::small_world(3), {0, 0});
    expect_stitched_selection_watertight(test::small_world(8), {-1, 2});
}

TEST(Stitch, MixedLevelSelectionIsWatertightNearTile2To31) {
    const int64_t far = int64_t{1} << 29;  // level-2 x = 2^29: level-0 tile 2^31
    expect_stitched_selection_watertight(test::small_world(3), {far, -far});
}

TEST(Stitch, SelectionOfTheDefaultWorldIsWatertight) {
    expect_stitched_selection_watertight(WorldParams{}, {0, 0});
}

TEST(Stitch, SelectionIsWatertightWithThePaperSampler) {
    WorldParams p = test::small_world(9);
    p.sampling.mode = SamplingMode::Paper;
    expect_stitched_selection_watertight(p, {0, 0});
    expect_stitched_selection_watertight(p, {3, -2});
}

