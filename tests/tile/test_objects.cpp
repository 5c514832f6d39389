// Things placed in the world: hedgerows on boundaries, no doubles at tile borders, sheep only
// where sheep belong.
#include "patchwork/build_tile.hpp"
#include "world/terrain_scratch.hpp"
#include "world/field_map.hpp"
#include "patchwork/region.hpp"

#include "support/test_support.hpp"
#include "tile/fields.hpp"
#include "tile/height_grid.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>

#include <glm/geometric.hpp>

using namespace patchwork;

namespace {

struct Placed {
    ModelKind kind;
    double x, y, z;  // metres in the world frame of the block (relative to tile (x0, z0)'s origin)
    glm::vec3 up;
};

std::vector<Placed> objects_of(const std::vector<Tile>& tiles, int64_t x0, int64_t z0) {
    std::vector<Placed> out;
    for (const Tile& t : tiles)
        for (const Instance& i : t.objects.items)
            out.push_back({i.kind, static_cast<double>(t.key.x - x0) * t.size_m + i.position.x, i.position.y,
                           static_cast<double>(t.key.z - z0) * t.size_m + i.position.z, i.up});
    return out;
}

// The sample position of a block-frame point.
SamplePos sample_pos(const WorldParams& p, int64_t x0, int64_t z0, double x, double z) {
    const double s = p.sample_spacing_m(), xs = x / s, zs = z / s;
    const double fx = std::floor(xs), fz = std::floor(zs);
    return {x0 * (p.tile.samples - 1) + static_cast<int64_t>(fx), z0 * (p.tile.samples - 1) + static_cast<int64_t>(fz), xs - fx, zs - fz};
}

} // namespace

TEST(Objects, HedgerowTreesStandOnFieldBoundaries) {
    const WorldParams p;
    const Terrain terrain(p);
    const FieldMap map(terrain);
    const std::vector<Tile> tiles = build_tiles(p, TileRegion{-1, 1, -1, 1}.coords(), 0);
    int checked = 0;
    for (const Placed& o : objects_of(tiles, -1, -1)) {
        if (o.kind != ModelKind::HedgerowTree) continue;
        const SamplePos s = sample_pos(p, -1, -1, o.x, o.z);
        std::vector<double> d;
        const FieldId f = map.field_at(s);
        for (int64_t dz = -2; dz <= 2; ++dz)
            for (int64_t dx = -2; dx <= 2; ++dx) d.push_back(std::sqrt(FieldMap::distance2(s, map.seed({f.cx + dx, f.cz + dz}))));
        std::sort(d.begin(), d.end());
        // On the bisector of its two nearest seeds, up to its 1/8-sample jitter (and float rounding).
        EXPECT_LT(d[1] - d[0], 0.3) << "tree at (" << o.x << ", " << o.z << ")";
        ++checked;
    }
    EXPECT_GT(checked, 100);
}

TEST(Objects, NoTwoObjectsCoincideInABlockOfTiles) {
    // Farmland near the origin, and far away at (2^31 - 4, -2^31 + 8).
    for (const auto& [x0, z0] : {std::pair<int64_t, int64_t>{-1, -1}, {(int64_t{1} << 31) - 4, -(int64_t{1} << 31) + 7}}) {
        const std::vector<Tile> tiles = build_tiles(WorldParams{}, TileRegion{x0, x0 + 2, z0, z0 + 2}.coords(), 0);
        std::vector<Placed> all = objects_of(tiles, x0, z0);
        ASSERT_GT(all.size(), 50u);
        std::sort(all.begin(), all.end(), [](const Placed& a, const Placed& b) { return a.x < b.x; });
        int close = 0;
        for (size_t i = 0; i < all.size(); ++i)
            for (size_t j = i + 1; j < all.size() && all[j].x - all[i].x < 0.05; ++j)
                close += std::abs(all[j].z - all[i].z) < 0.05;
        EXPECT_EQ(close, 0) << "objects doubled (at a tile border?)";
        // Every object lies inside its own tile's half-open square.
        for (const Tile& t : tiles)
            for (const Instance& i : t.objects.items) {
                EXPECT_GE(i.position.x, 0.0f);
                EXPECT_LT(i.position.x, static_cast<float>(t.size_m));
                EXPECT_GE(i.position.z, 0.0f);
                EXPECT_LT(i.position.z, static_cast<float>(t.size_m));
            }
    }
}

TEST(Objects, HedgerowsRunAcrossTileEdgesWithoutAGap) {
    WorldParams p;
    p.objects.gate_chance = 0.0;
    const Terrain terrain(p);
    const FieldMap map(terrain);
    const std::vector<Tile> tiles = build_tiles(p, TileRegion{0, 1, 0, 0}.coords(), 0);
    const std::vector<Placed> all = objects_of(tiles, 0, 0);
    // Where a farmland boundary crosses the shared edge x = S, a hedgerow tree stands within
    // one spacing of the crossing, on one side or the other.
    TerrainScratch ts;
    HeightGrid g;
    BuildContext ctx;
    sample_heights(ctx, terrain, TileKey{0, 0, 0}, ts, g);
    TileFields f;
    FieldsScratch fs;
    build_tile_fields(ctx, map, g, fs, f);
    ASSERT_FALSE(f.crossings[kRight].empty());
    for (const FieldCrossing& c : f.crossings[kRight]) {
        const double cx = p.tile.size_m, cz = c.k * p.sample_spacing_m();
        double nearest = 1e9;
        for (const Placed& o : all)
            if (o.kind == ModelKind::HedgerowTree) nearest = std::min(nearest, std::hypot(o.x - cx, o.z - cz));
        EXPECT_LE(nearest, p.objects.hedgerow_spacing_m + 1.5) << "gap at the edge near z = " << cz;
    }
}

TEST(Objects, ObjectsStandOnTheDrawnSurfaceAndSheepAlongItsNormal) {
    BuildContext ctx;
    const Tile t = build_tile(WorldParams{}, TileCoord{0, 0}, ctx);
    int sheep = 0;
    for (const Instance& i : t.objects.items) {
        if (i.kind == ModelKind::Cloud) continue;
        // The triangle under the anchor.
        bool found = false;
        const TileMesh& m = t.terrain;
        for (size_t k = 0; k < m.indices.size() && !found; k += 3) {
            const glm::vec3 &a = m.positions[m.indices[k]], &b = m.positions[m.indices[k + 1]], &c = m.positions[m.indices[k + 2]];
            const double d = (double(b.x) - a.x) * (c.z - a.z) - (double(b.z) - a.z) * (c.x - a.x);
            const double wb = ((i.position.x - a.x) * (c.z - a.z) - (i.position.z - a.z) * (c.x - a.x)) / d;
            const double wc = ((b.x - a.x) * (i.position.z - a.z) - (b.z - a.z) * (i.position.x - a.x)) / d;
            const double wa = 1 - wb - wc;
            if (wa < -1e-6 || wb < -1e-6 || wc < -1e-6) continue;
            found = true;
            EXPECT_NEAR(i.position.y, wa * a.y + wb * b.y + wc * c.y, 1e-3) << model_name(i.kind) << " floats or sinks";
            if (i.kind == ModelKind::Sheep) {
                ++sheep;
                EXPECT_GT(glm::dot(glm::dvec3(i.up), glm::dvec3(m.face_normals[k / 3])), 0.9999);
            }
        }
        EXPECT_TRUE(found);
    }
    EXPECT_GT(sheep, 0);
}

TEST(Objects, SheepGrazeOnlyInPasturesApartFromEachOtherAndFromTrees) {
    const WorldParams p;
    const Terrain terrain(p);
    const FieldMap map(terrain);
    const std::vector<Tile> tiles = build_tiles(p, TileRegion{-1, 1, -1, 1}.coords(), 0);
    const std::vector<Placed> all = objects_of(tiles, -1, -1);
    int sheep = 0;
    for (const Placed& o : all) {
        if (o.kind != ModelKind::Sheep) continue;
        ++sheep;
        const SamplePos s = sample_pos(p, -1, -1, o.x, o.z);
        const FieldId f = map.field_at(s);
        EXPECT_EQ(map.crop(f), Crop::Pasture);
        EXPECT_TRUE(map.is_farmland(f));
        EXPECT_GT(o.y, p.water.level_m);
        for (const Placed& q : all) {
            if (&q == &o || q.kind == ModelKind::Cloud) continue;
            EXPECT_GE(std::hypot(q.x - o.x, q.z - o.z), p.objects.sheep_spacing_m - 1e-3)
                << model_name(q.kind) << " too close to a sheep";
        }
        EXPECT_GT(o.up.y, 0.9f) << "not on steep ground";
    }
    EXPECT_GT(sheep, 20);
}

TEST(Objects, TilesReportTheirObjectCounts) {
    BuildContext ctx;
    const Tile t = build_tile(WorldParams{}, TileCoord{0, 0}, ctx);
    EXPECT_EQ(t.stats.hedgerow_trees, t.objects.count(ModelKind::HedgerowTree));
    EXPECT_EQ(t.stats.sheep, t.objects.count(ModelKind::Sheep));
    EXPECT_GT(t.stats.hedgerow_trees, 0u);
}
