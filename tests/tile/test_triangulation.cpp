// The mesh stage: constrained Delaunay (CGAL's own check), orientation, no degenerate
// triangles, full coverage, and the paper's sampler behaving as described.
#include "patchwork/build_tile.hpp"
#include "tile/mesh_error.hpp"

#include "support/staged_tile.hpp"
#include "support/test_support.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <set>

using namespace patchwork;

namespace {

void expect_good_mesh(const test::StagedTile& t) {
    ASSERT_TRUE(t.report.checked);
    EXPECT_TRUE(t.report.valid) << "CGAL's is_valid() failed: not constrained Delaunay";
    const TileMesh& m = t.mesh;
    ASSERT_GT(m.triangle_count(), 0u);
    int not_ccw = 0, degenerate = 0;
    for (size_t k = 0; k < m.indices.size(); k += 3) {
        const uint32_t a = m.indices[k], b = m.indices[k + 1], c = m.indices[k + 2];
        if (a == b || b == c || a == c) ++degenerate;
        const glm::vec3 &pa = m.positions[a], &pb = m.positions[b], &pc = m.positions[c];
        // y component of (b-a)×(c-a): positive = counter-clockwise seen from above.
        const double cross_y = (double(pb.z) - pa.z) * (double(pc.x) - pa.x) - (double(pb.x) - pa.x) * (double(pc.z) - pa.z);
        if (cross_y == 0.0) ++degenerate;
        else if (cross_y < 0.0) ++not_ccw;
    }
    EXPECT_EQ(not_ccw, 0);
    EXPECT_EQ(degenerate, 0);
    // The triangles cover the tile exactly once: areas sum to the tile's area, every sample is covered.
    double area = 0.0;
    for (size_t k = 0; k < m.indices.size(); k += 3) {
        const glm::vec3 &pa = m.positions[m.indices[k]], &pb = m.positions[m.indices[k + 1]], &pc = m.positions[m.indices[k + 2]];
        area += 0.5 * ((double(pb.z) - pa.z) * (double(pc.x) - pa.x) - (double(pb.x) - pa.x) * (double(pc.z) - pa.z));
    }
    EXPECT_NEAR(area, t.grid.size_m * t.grid.size_m, 1e-6 * t.grid.size_m * t.grid.size_m);
    EXPECT_EQ(measure_mesh_error(t.grid, m).uncovered, 0u);
}

} // namespace

TEST(Triangulation, DefaultTilesAreConstrainedDelaunayCounterClockwiseAndNonDegenerate) {
    for (TileCoord c : {TileCoord{0, 0}, TileCoord{5, -3}, TileCoord{-40, 17}}) expect_good_mesh(test::run_stages(WorldParams{}, c));
}

TEST(Triangulation, SmallWorldTilesOnSeveralSeedsAreValid) {
    for (int64_t seed : {1, 5, 9})
        for (TileCoord c : {TileCoord{0, 0}, TileCoord{-3, 2}}) expect_good_mesh(test::run_stages(test::small_world(seed), c));
}

TEST(Triangulation, TheBorderChainIsTheTileOutlineAndIsConstrained) {
    const test::StagedTile t = test::run_stages(WorldParams{}, TileCoord{2, 2});
    const int n = t.grid.samples;
    const auto& chain = t.border.chain;
    ASSERT_GE(chain.size(), 4u);
    EXPECT_EQ(chain.front(), glm::ivec2(0, 0));
    int corners = 0;
    for (const glm::ivec2& s : chain) {
        EXPECT_TRUE(s.x == 0 || s.x == n - 1 || s.y == 0 || s.y == n - 1);
        corners += (s.x == 0 || s.x == n - 1) && (s.y == 0 || s.y == n - 1);
    }
    EXPECT_EQ(corners, 4);
    // Every consecutive pair of chain vertices is an edge of exactly one triangle.
    std::set<std::pair<uint32_t, uint32_t>> edges;
    for (size_t k = 0; k < t.mesh.indices.size(); k += 3)
        for (int e = 0; e < 3; ++e) {
            uint32_t a = t.mesh.indices[k + e], b = t.mesh.indices[k + (e + 1) % 3];
            edges.insert({std::min(a, b), std::max(a, b)});
        }
    const uint32_t nb = t.mesh.border_vertex_count;
    EXPECT_EQ(nb, chain.size());
    for (uint32_t k = 0; k < nb; ++k) EXPECT_TRUE(edges.count({std::min(k, (k + 1) % nb), std::max(k, (k + 1) % nb)}));
}

TEST(PaperSampler, ThresholdSamplingPrefersFeaturesAndTheMixIsRespected) {
    // Candidates 0..99 with change = k/100 (candidates above 0.5 count as features).
    std::vector<float> change(100);
    std::vector<uint64_t> key(100);
    for (int k = 0; k < 100; ++k) change[k] = k / 100.0f, key[k] = hash_coords(1, HashPurpose::InteriorSample, k);
    WorldParams::Sampling sp;
    sp.threshold = 0.5;
    sp.mix_threshold = 1.0, sp.mix_importance = 0.0, sp.mix_random = 0.0;
    SamplingScratch s;
    paper_sample(change, key, 10, sp, s);
    ASSERT_EQ(s.chosen.size(), 10u);
    for (uint32_t k : s.chosen) EXPECT_GE(k, 90u) << "threshold sampling keeps the largest changes";

    sp.mix_threshold = 0.0, sp.mix_importance = 1.0;
    paper_sample(change, key, 10, sp, s);
    ASSERT_EQ(s.chosen.size(), 10u);
    for (uint32_t k : s.chosen) EXPECT_LE(change[k], 0.5f) << "importance sampling picks low-change samples";

    sp.mix_threshold = 0.5, sp.mix_importance = 0.3, sp.mix_random = 0.2;
    paper_sample(change, key, 20, sp, s);
    EXPECT_EQ(s.chosen.size(), 20u);
    EXPECT_TRUE(std::is_sorted(s.chosen.begin(), s.chosen.end()));
    EXPECT_EQ(std::adjacent_find(s.chosen.begin(), s.chosen.end()), s.chosen.end()) << "no candidate twice";
}

TEST(PaperSampler, MoreDensityGivesMoreTrianglesAndLessError) {
    WorldParams sparse, dense;
    sparse.sampling.mode = dense.sampling.mode = SamplingMode::Paper;
    sparse.sampling.density = 0.01;
    dense.sampling.density = 0.08;
    BuildContext ctx;
    const Tile a = build_tile(sparse, TileCoord{1, 1}, ctx, TileBuildOptions{.measure_error = true}), b = build_tile(dense, TileCoord{1, 1}, ctx, TileBuildOptions{.measure_error = true});
    EXPECT_LT(a.stats.triangles, b.stats.triangles);
    EXPECT_LT(b.stats.rms_error_m, a.stats.rms_error_m);
}

TEST(TileContents, WaterAppearsOnlyWhereTheTerrainDipsBelowTheWaterLevel) {
    const WorldParams p = test::small_world();
    int wet = 0, dry = 0;
    for (int64_t x = -10; x <= 10; ++x) {
        BuildContext ctx;
        const Tile t = build_tile(p, TileCoord{x, 0}, ctx);
        if (t.stats.height_min_m < p.water.level_m) {
            ++wet;
            EXPECT_GT(t.water.triangle_count(), 0u);
            for (const auto& v : t.water.positions) EXPECT_EQ(v.y, static_cast<float>(p.water.level_m));
        } else {
            ++dry;
            EXPECT_EQ(t.water.triangle_count(), 0u);
        }
    }
    EXPECT_GT(wet, 0);
    EXPECT_GT(dry, 0);
}

TEST(TileContents, ColourModesFollowTheirDefinitions) {
    WorldParams h;
    h.color.mode = ColorMode::Height;
    BuildContext ctx;
    const Tile t = build_tile(h, TileCoord{0, 0}, ctx);
    // Height mode: grey, brighter for higher triangles.
    double hi_sum = 0, lo_sum = 0;
    int hi_n = 0, lo_n = 0;
    const double mid = 0.5 * (t.stats.height_min_m + t.stats.height_max_m);
    for (size_t k = 0; k < t.terrain.triangle_count(); ++k) {
        const auto c = t.terrain.face_colors[k];
        EXPECT_TRUE(c.r == c.g && c.g == c.b);
        const double y = (t.terrain.positions[t.terrain.indices[3 * k]].y + t.terrain.positions[t.terrain.indices[3 * k + 1]].y +
                          t.terrain.positions[t.terrain.indices[3 * k + 2]].y) / 3.0;
        (y > mid ? hi_sum : lo_sum) += c.r;
        (y > mid ? hi_n : lo_n) += 1;
    }
    ASSERT_GT(hi_n, 0);
    ASSERT_GT(lo_n, 0);
    EXPECT_GT(hi_sum / hi_n, lo_sum / lo_n);

    // Normal mode: steeper triangles are darker.
    WorldParams n;
    n.color.mode = ColorMode::Normal;
    const Tile u = build_tile(n, TileCoord{0, 0}, ctx);
    for (size_t k = 0; k < u.terrain.triangle_count(); ++k) {
        const auto c = u.terrain.face_colors[k];
        const float ny = u.terrain.face_normals[k].y;
        EXPECT_NEAR(c.r / 255.0, std::clamp((ny - 0.5) / 0.5, 0.0, 1.0), 1.0 / 255.0 + 1e-6);
    }
}
