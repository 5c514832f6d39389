// The patchwork of fields: a global Voronoi map, crisp constrained boundaries, seam-safe
// crossings, crops.
#include "patchwork/build_tile.hpp"
#include "world/terrain_scratch.hpp"
#include "world/field_map.hpp"
#include "tile/fields.hpp"
#include "patchwork/region.hpp"

#include "support/staged_tile.hpp"
#include "support/test_support.hpp"

#include <gtest/gtest.h>

#include <map>
#include <set>

#include <glm/geometric.hpp>

using namespace patchwork;

TEST(Fields, NeighboursFindTheSameCrossingsOnTheirSharedEdge) {
    const WorldParams p;
    const Terrain terrain(p);
    const FieldMap map(terrain);
    int crossings = 0;
    for (TileCoord c : {TileCoord{0, 0}, TileCoord{-3, 4}, TileCoord{(int64_t{1} << 31) - 2, -(int64_t{1} << 31) + 1}}) {
        TerrainScratch ts;
        HeightGrid a, b, up;
        BuildContext ctx;
        sample_heights(ctx, terrain, TileKey::level0(c), ts, a);
        sample_heights(ctx, terrain, TileKey{0, c.x + 1, c.z}, ts, b);
        sample_heights(ctx, terrain, TileKey{0, c.x, c.z + 1}, ts, up);
        TileFields fa, fb, fu;
        FieldsScratch fs;
        build_tile_fields(ctx, map, a, fs, fa);
        build_tile_fields(ctx, map, b, fs, fb);
        build_tile_fields(ctx, map, up, fs, fu);
        const auto same = [](const std::vector<FieldCrossing>& x, const std::vector<FieldCrossing>& y) {
            if (x.size() != y.size()) return false;
            for (size_t k = 0; k < x.size(); ++k)
                if (x[k].k != y[k].k || !(x[k].a == y[k].a) || !(x[k].b == y[k].b)) return false;
            return true;
        };
        EXPECT_TRUE(same(fa.crossings[kRight], fb.crossings[kLeft]));
        EXPECT_TRUE(same(fa.crossings[kTop], fu.crossings[kBottom]));
        crossings += static_cast<int>(fa.crossings[kRight].size() + fa.crossings[kTop].size());
    }
    EXPECT_GT(crossings, 0) << "the default world should have fields across these edges";
}

TEST(Fields, ACacheSetUpFromAnotherCopiesExactlyWhatTheMapWouldSay) {
    const Terrain terrain{WorldParams{}};
    const FieldMap map(terrain);
    // A tile's cache with its farmland flags decided, then one over a window that overlaps it
    // partly (as a coarser edge's does): every cell must answer as the map does, copied or not.
    TileFields tile, edge;
    tile.reset(map, -3, 2, 4, 9);
    int farmland = 0;
    for (int64_t cz = 2; cz <= 9; ++cz)
        for (int64_t cx = -3; cx <= 4; ++cx) farmland += tile.is_farmland(map, {cx, cz});
    edge.reset(map, 1, 6, 14, 8, &tile);
    for (int64_t cz = 5; cz <= 9; ++cz)
        for (int64_t cx = 0; cx <= 15; ++cx) {
            const FieldId f{cx, cz};
            const SamplePos a = edge.seed(map, f), b = map.seed(f);
            EXPECT_TRUE(a.ix == b.ix && a.iz == b.iz && a.fx == b.fx && a.fz == b.fz) << cx << " " << cz;
            EXPECT_EQ(edge.is_farmland(map, f), map.is_farmland(f)) << cx << " " << cz;
        }
    EXPECT_GT(farmland, 0) << "the window should hold farmland, or the copied flags test nothing";
    EXPECT_LT(farmland, 64) << "and land that is not farmland";
}

TEST(Fields, EveryFieldBoundaryIsMadeOfMeshEdges) {
    // No triangle straddles two fields: each constraint segment is covered by mesh edges.
    for (const SamplingMode mode : {SamplingMode::Adaptive, SamplingMode::Paper}) {
        WorldParams p;
        p.sampling.mode = mode;
        for (TileCoord c : {TileCoord{0, 0}, TileCoord{1, 1}, TileCoord{-4, 3}}) {
            const test::StagedTile t = test::run_stages(p, c);
            ASSERT_TRUE(t.report.valid);
            const double inv = 1.0 / t.grid.spacing_m;
            std::vector<glm::dvec2> v;
            for (const auto& q : t.mesh.positions) v.emplace_back(q.x * inv, q.z * inv);
            for (const FieldSegment& s : t.fields.segments) {
                const glm::dvec2 a(s.a), b(s.b);
                const double len = glm::length(b - a);
                double covered = 0.0;
                std::set<std::pair<uint32_t, uint32_t>> seen;
                for (size_t k = 0; k < t.mesh.indices.size(); k += 3)
                    for (int e = 0; e < 3; ++e) {
                        uint32_t i = t.mesh.indices[k + e], j = t.mesh.indices[k + (e + 1) % 3];
                        if (i > j) std::swap(i, j);
                        const auto on = [&](glm::dvec2 q) {
                            const double cross = (b.x - a.x) * (q.y - a.y) - (b.y - a.y) * (q.x - a.x);
                            const double t = glm::dot(q - a, b - a) / (len * len);
                            return std::abs(cross) < 1e-6 && t > -1e-9 && t < 1 + 1e-9;
                        };
                        if (on(v[i]) && on(v[j]) && seen.insert({i, j}).second) covered += glm::length(v[j] - v[i]);
                    }
                EXPECT_NEAR(covered, len, 1e-6) << to_string(mode) << " segment (" << s.a.x << "," << s.a.y << ")-(" << s.b.x << "," << s.b.y << ")";
            }
            if (c.x == 0 && c.z == 0) {
                EXPECT_GT(t.fields.segments.size(), 3u) << "expected field boundaries in a lowland tile";
            }
        }
    }
}

TEST(Fields, FarmlandIsPaintedInTheLowlandAndNotInTheMountains) {
    BuildContext ctx;
    const WorldParams p;
    EXPECT_GT(build_tile(p, TileCoord{0, 0}, ctx).stats.fields, 3u);
    EXPECT_EQ(build_tile(p, TileCoord{2, 21}, ctx).stats.fields, 0u);  // mountains
    EXPECT_EQ(build_tile(p, TileCoord{10, -14}, ctx).stats.fields, 0u);  // open water
}

TEST(Fields, PastureIsTheMostCommonCrop) {
    const Terrain terrain{WorldParams{}};
    const FieldMap map(terrain);
    std::map<Crop, int> count;
    for (int64_t z = 0; z < 60; ++z)
        for (int64_t x = 0; x < 60; ++x) ++count[map.crop({x, z})];
    EXPECT_EQ(count.size(), static_cast<size_t>(Crop::Count));
    for (const auto& [crop, n] : count)
        if (crop != Crop::Pasture) {
            EXPECT_GT(count[Crop::Pasture], n) << crop_name(crop);
        }
}
