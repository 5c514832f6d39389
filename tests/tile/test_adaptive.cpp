// The adaptive mesher (greedy insertion): its error bound is real, its border is stitched, its
// ties are broken by error, and the paper sampler is still there.
#include "patchwork/build_tile.hpp"
#include "tile/greedy_mesher.hpp"
#include "patchwork/hash.hpp"
#include "tile/triangle_scan.hpp"
#include "tile/image_mesher.hpp"
#include "patchwork/region.hpp"

#include "support/staged_tile.hpp"
#include "support/test_support.hpp"

#include <gtest/gtest.h>
#include <tbb/global_control.h>

#include <algorithm>
#include <array>
#include <bit>
#include <cmath>
#include <fstream>
#include <map>
#include <set>

using namespace patchwork;

namespace {

// An independent brute force: every sample against every triangle that contains it.
double brute_force_max_error(const WorldParams& p, const Tile& t) {
    const Terrain terrain(p);
    const int n = static_cast<int>(p.tile.samples);
    const double s = p.sample_spacing_m();
    const TileMesh& m = t.terrain;
    double worst = 0.0;
    for (int j = 0; j < n; ++j)
        for (int i = 0; i < n; ++i) {
            const double h = static_cast<float>(terrain.height_at_sample(t.key.x * (n - 1) + i, t.key.z * (n - 1) + j));
            const double x = i * s, z = j * s;
            bool found = false;
            for (size_t k = 0; k < m.indices.size() && !found; k += 3) {
                const glm::vec3 &a = m.positions[m.indices[k]], &b = m.positions[m.indices[k + 1]], &c = m.positions[m.indices[k + 2]];
                const double d = (b.x - a.x) * (c.z - a.z) - (b.z - a.z) * (c.x - a.x);
                const double wb = ((x - a.x) * (c.z - a.z) - (z - a.z) * (c.x - a.x)) / d;
                const double wc = ((b.x - a.x) * (z - a.z) - (b.z - a.z) * (x - a.x)) / d;
                const double wa = 1.0 - wb - wc;
                if (wa < -1e-9 || wb < -1e-9 || wc < -1e-9) continue;
                found = true;
                worst = std::max(worst, std::abs(wa * a.y + wb * b.y + wc * c.y - h));
            }
            EXPECT_TRUE(found) << "sample (" << i << ", " << j << ") is not covered";
        }
    return worst;
}

} // namespace

// Builds that measure the mesh's error over every sample (off by default: bake, serve and the
// viewer do not ask for it).
const TileBuildOptions kMeasured{.measure_error = true};

TEST(AdaptiveMesher, TheReportedMaxErrorIsTheTrueMaxOverEverySample) {
    for (int64_t seed : {1, 4}) {
        const WorldParams p = test::small_world(seed);
        for (TileCoord c : {TileCoord{0, 0}, TileCoord{3, -2}}) {
            BuildContext ctx;
            const Tile t = build_tile(p, c, ctx, kMeasured);
            EXPECT_NEAR(t.stats.max_error_m, brute_force_max_error(p, t), 1e-5) << "seed " << seed;
        }
    }
    BuildContext ctx;
    WorldParams def;
    def.tile.samples = 129;  // a mountain tile at half resolution keeps the brute force quick
    const Tile t = build_tile(def, TileCoord{2, 21}, ctx, kMeasured);
    EXPECT_GT(t.stats.triangles, 1000u) << "expected mountains here";
    EXPECT_NEAR(t.stats.max_error_m, brute_force_max_error(def, t), 1e-5);
}

TEST(AdaptiveMesher, TheErrorBoundHoldsOnSeveralSeedsAndFarFromTheOrigin) {
    for (int64_t seed : {1, 2, 3, 11}) {
        WorldParams p;
        p.seed = seed;
        const std::vector<Tile> tiles = build_tiles(p, TileRegion{-2, 1, -1, 1}.coords(), 0, kMeasured);
        for (const Tile& t : tiles) {
            ASSERT_FALSE(t.stats.budget_reached);
            EXPECT_GT(t.stats.max_error_m, 0.0) << "the error was not measured";
            EXPECT_LE(t.stats.max_error_m, t.stats.max_error_bound_m) << "seed " << seed;
            EXPECT_GT(t.stats.max_error_bound_m, 0.0);
        }
    }
    const int64_t fx = (int64_t{1} << 31) - 2, fz = -(int64_t{1} << 31) + 1;
    for (const Tile& t : build_tiles(WorldParams{}, TileRegion{fx - 1, fx + 1, fz - 1, fz + 1}.coords(), 0, kMeasured)) {
        EXPECT_GT(t.stats.max_error_m, 0.0) << "the error was not measured";
        EXPECT_LE(t.stats.max_error_m, t.stats.max_error_bound_m);
    }
}

TEST(AdaptiveMesher, ATighterBoundGivesMoreTrianglesAndLessError) {
    WorldParams coarse, fine;
    coarse.sampling.max_error = 0.002;
    fine.sampling.max_error = 0.0004;
    BuildContext ctx;
    const Tile a = build_tile(coarse, TileCoord{-10, 2}, ctx, kMeasured), b = build_tile(fine, TileCoord{-10, 2}, ctx, kMeasured);
    EXPECT_LT(a.stats.triangles, b.stats.triangles);
    EXPECT_LT(b.stats.max_error_m, a.stats.max_error_m);
    EXPECT_LE(b.stats.max_error_m, b.stats.max_error_bound_m);
}

TEST(AdaptiveMesher, TheTriangleBudgetStopsMeshingAndIsReported) {
    WorldParams p;
    p.sampling.max_triangles = 300;
    BuildContext ctx;
    const Tile t = build_tile(p, TileCoord{2, 21}, ctx, kMeasured);
    EXPECT_LE(t.stats.triangles, 300u);
    EXPECT_TRUE(t.stats.budget_reached);
    EXPECT_GT(t.stats.max_error_m, t.stats.max_error_bound_m);
}

TEST(AdaptiveMesher, EdgeSamplesMeetTheBoundAlongTheEdge) {
    std::vector<float> profile(200);
    for (int k = 0; k < 200; ++k)
        profile[k] = static_cast<float>(10.0 * std::sin(k * 0.07) + 3.0 * std::sin(k * 0.31) + (k % 17 == 0 ? 2.0 : 0.0));
    for (double bound : {0.0, 0.05, 0.5, 3.0}) {
        std::vector<int> picks;
        EdgeSampleScratch scratch;
        greedy_edge_samples(profile, bound, scratch, picks);
        ASSERT_GE(picks.size(), 2u);
        EXPECT_EQ(picks.front(), 0);
        EXPECT_EQ(picks.back(), 199);
        EXPECT_TRUE(std::is_sorted(picks.begin(), picks.end()));
        for (size_t a = 0; a + 1 < picks.size(); ++a)
            for (int k = picks[a]; k <= picks[a + 1]; ++k) {
                const double t = static_cast<double>(k - picks[a]) / (picks[a + 1] - picks[a]);
                const double lerp = profile[picks[a]] + t * (profile[picks[a + 1]] - profile[picks[a]]);
                EXPECT_LE(std::abs(lerp - profile[k]), bound + 1e-6) << "bound " << bound << " at " << k;
            }
        if (bound == 0.0) {
            EXPECT_GT(picks.size(), 150u);
        }
    }
}

TEST(AdaptiveMesher, CocircularDiagonalsAreChosenByErrorNotByTheTriangulator) {
    // A 3×3 grid (rows drawn top = j 2), meshed from its four corners only. The corners are
    // co-circular, so both diagonals are Delaunay and the triangulator alone would pick the same
    // one for both grids (the points are the same); the bound (0.6) is loose enough that no
    // point is inserted.
    //   ridge along (0,0)-(2,2):      ridge along (2,0)-(0,2):
    //     0   .5  1                     1   .5  0
    //     0   .5  .5                    .5  .5  0
    //     0   0   0                     0   0   0   <- j = 0 (interior sample (1,1) = .5)
    // The mesh must use the diagonal along the ridge: the centre's error is then 0, not 0.5.
    const auto error_at_centre = [](std::vector<float> rows_bottom_up) {
        const GridView g{3, 3, rows_bottom_up.data(), 3};
        const std::vector<glm::ivec2> chain = {{0, 0}, {2, 0}, {2, 2}, {0, 2}};
        GreedyMeshOptions opt;
        opt.max_error = 0.6;
        GreedyMeshResult r;
        GreedyMeshScratch scratch;
        greedy_mesh(g, chain, opt, scratch, r);
        EXPECT_EQ(r.vertices.size(), 4u);
        std::vector<glm::vec3> pos;
        for (glm::ivec2 v : r.vertices) pos.emplace_back(v.x, rows_bottom_up[v.y * 3 + v.x], v.y);
        double at_centre = -1.0;
        for (size_t k = 0; k < r.indices.size(); k += 3) {
            const glm::vec3 &a = pos[r.indices[k]], &b = pos[r.indices[k + 1]], &c = pos[r.indices[k + 2]];
            const double d = (b.x - a.x) * (c.z - a.z) - (b.z - a.z) * (c.x - a.x);
            const double wb = ((1 - a.x) * (c.z - a.z) - (1 - a.z) * (c.x - a.x)) / d;
            const double wc = ((b.x - a.x) * (1 - a.z) - (b.z - a.z) * (1 - a.x)) / d;
            const double wa = 1 - wb - wc;
            if (wa >= -1e-12 && wb >= -1e-12 && wc >= -1e-12) at_centre = std::abs(wa * a.y + wb * b.y + wc * c.y - rows_bottom_up[4]);
        }
        return at_centre;
    };
    const std::vector<float> ridge_a = {0, 0, 0, /**/ 0, .5f, .5f, /**/ 0, .5f, 1};  // rows j = 0, 1, 2
    const std::vector<float> ridge_b = {0, 0, 0, /**/ .5f, .5f, 0, /**/ 1, .5f, 0};
    EXPECT_EQ(error_at_centre(ridge_a), 0.0);
    EXPECT_EQ(error_at_centre(ridge_b), 0.0);
}

// The vectorised triangle scan against the plain loop: the same sample and the same error bits
// on every instruction set, over a mountain tile's heights, a grid of few distinct heights (ties
// everywhere: the first sample in row order must win), a flat grid and one narrower than a
// vector, for thin, large and random triangles.
TEST(AdaptiveMesher, TheTriangleScanFindsThePlainLoopsSampleWithEveryInstructionSet) {
    const test::StagedTile mountain = test::run_stages(WorldParams{}, TileCoord{-6, -5});
    const auto grid_of = [](int w, int h, auto height) {
        std::vector<float> v(static_cast<size_t>(w) * h);
        for (int j = 0; j < h; ++j)
            for (int i = 0; i < w; ++i) v[static_cast<size_t>(j) * w + i] = height(i, j);
        return v;
    };
    const std::vector<float> steps = grid_of(61, 47, [](int i, int j) {
        return static_cast<float>(hash_coords(3, HashPurpose::DetailGradient, i, j) >> 62);  // 0..3
    });
    const std::vector<float> flat = grid_of(40, 40, [](int, int) { return 1.5f; });
    const std::vector<float> narrow = grid_of(9, 30, [](int i, int j) { return static_cast<float>(i * j % 7); });
    struct Case {
        GridView g;
        const char* name;
    };
    const Case cases[] = {{mountain.grid.tile_view(), "mountain tile"},
                          {{61, 47, steps.data(), 61}, "four heights"},
                          {{40, 40, flat.data(), 40}, "flat"},
                          {{9, 30, narrow.data(), 9}, "narrow"}};
    size_t compared = 0, nonempty = 0;
    test::for_each_simd_level([&](SimdLevel level) {
        for (const Case& c : cases) {
            const int w = c.g.width, h = c.g.height;
            std::vector<std::array<glm::ivec2, 3>> triangles = {
                {glm::ivec2(0, 0), glm::ivec2(w - 1, 0), glm::ivec2(w - 1, h - 1)},  // half the grid
                {glm::ivec2(0, 0), glm::ivec2(w - 1, h - 1), glm::ivec2(0, h - 1)},
                {glm::ivec2(0, 0), glm::ivec2(w - 1, 1), glm::ivec2(1, 2)},          // thin
                {glm::ivec2(2, 1), glm::ivec2(3, h - 1), glm::ivec2(1, h - 2)}};
            for (uint64_t k = 0; k < 400; ++k) {
                std::array<glm::ivec2, 3> t;
                for (int v = 0; v < 3; ++v) {
                    const uint64_t r = hash_coords(11, HashPurpose::DetailGradient, static_cast<int64_t>(k), v);
                    t[v] = glm::ivec2(static_cast<int>(r % static_cast<uint64_t>(w)), static_cast<int>((r >> 32) % static_cast<uint64_t>(h)));
                }
                const int64_t o = static_cast<int64_t>(t[1].x - t[0].x) * (t[2].y - t[0].y) - static_cast<int64_t>(t[1].y - t[0].y) * (t[2].x - t[0].x);
                if (o < 0) std::swap(t[1], t[2]);  // counter-clockwise
                triangles.push_back(t);
            }
            for (const auto& t : triangles) {
                const TriangleWorst want = worst_in_triangle_scalar(c.g, t[0], t[1], t[2]);
                const TriangleWorst got = worst_in_triangle(c.g, t[0], t[1], t[2]);
                ASSERT_EQ(std::bit_cast<uint64_t>(got.error), std::bit_cast<uint64_t>(want.error))
                    << simd_level_name(level) << ", " << c.name << ": (" << t[0].x << "," << t[0].y << ") (" << t[1].x << ","
                    << t[1].y << ") (" << t[2].x << "," << t[2].y << ")";
                ASSERT_EQ(got.x, want.x) << simd_level_name(level) << ", " << c.name;
                ASSERT_EQ(got.y, want.y) << simd_level_name(level) << ", " << c.name;
                ++compared;
                nonempty += want.error >= 0.0;
            }
        }
    });
    EXPECT_GT(nonempty, compared / 2);  // most triangles hold samples: the comparison is not vacuous
}

// Which samples a scan visits, against the definition: those inside the triangle or on its
// edges (orient >= 0 for all three), off the grid's outer rows and columns. One raised sample on
// a flat grid is found (error 1) exactly when it is visited; every sample of each triangle's
// bounding box and its surroundings is tried, for triangles of every orientation, with edges of
// both signs of slope and corners off the grid's border. An off-by-one row bound (the floor of a
// negative quotient, say) fails it.
TEST(AdaptiveMesher, TheTriangleScanVisitsExactlyTheSamplesInsideTheTriangle) {
    constexpr int w = 23, h = 19;
    std::vector<float> grid(static_cast<size_t>(w) * h, 0.0f);
    const GridView g{w, h, grid.data(), static_cast<size_t>(w)};
    size_t visited = 0, tried = 0;
    test::for_each_simd_level([&](SimdLevel level) {
        for (uint64_t k = 0; k < 150; ++k) {
            std::array<glm::ivec2, 3> t;
            for (int v = 0; v < 3; ++v) {
                const uint64_t r = hash_coords(17, HashPurpose::DetailGradient, static_cast<int64_t>(k), v);
                t[v] = glm::ivec2(static_cast<int>(r % w), static_cast<int>((r >> 32) % h));
            }
            const auto orient = [](glm::ivec2 a, glm::ivec2 b, glm::ivec2 c) {
                return static_cast<int64_t>(b.x - a.x) * (c.y - a.y) - static_cast<int64_t>(b.y - a.y) * (c.x - a.x);
            };
            if (orient(t[0], t[1], t[2]) < 0) std::swap(t[1], t[2]);
            if (orient(t[0], t[1], t[2]) <= 1) continue;  // no sample but the corners
            for (int y = 0; y < h; ++y)
                for (int x = 0; x < w; ++x) {
                    const glm::ivec2 s(x, y);
                    if (s == t[0] || s == t[1] || s == t[2]) continue;  // the plane passes through a corner
                    const bool inside = orient(t[0], t[1], s) >= 0 && orient(t[1], t[2], s) >= 0 && orient(t[2], t[0], s) >= 0;
                    const bool interior = x > 0 && y > 0 && x < w - 1 && y < h - 1;
                    grid[static_cast<size_t>(y) * w + x] = 1.0f;
                    const TriangleWorst scalar = worst_in_triangle_scalar(g, t[0], t[1], t[2]);
                    const TriangleWorst vector = worst_in_triangle(g, t[0], t[1], t[2]);
                    grid[static_cast<size_t>(y) * w + x] = 0.0f;
                    const bool found = scalar.error == 1.0 && scalar.x == x && scalar.y == y;
                    ASSERT_EQ(found, inside && interior) << "sample (" << x << "," << y << ") of (" << t[0].x << "," << t[0].y << ") ("
                                                         << t[1].x << "," << t[1].y << ") (" << t[2].x << "," << t[2].y << ")";
                    ASSERT_EQ(vector.error, scalar.error) << simd_level_name(level);
                    ASSERT_EQ(vector.x, scalar.x) << simd_level_name(level);
                    visited += found;
                    ++tried;
                }
        }
    });
    EXPECT_GT(visited, tried / 20);  // not vacuous: many raised samples lay inside
}

TEST(AdaptiveMesher, ThePaperSamplerIsStillSelectableAndWatertight) {
    WorldParams p;
    p.sampling.mode = SamplingMode::Paper;
    const std::vector<Tile> paper = build_tiles(p, TileRegion{0, 1, 0, 0}.coords(), 1);
    const std::vector<Tile> adaptive = build_tiles(WorldParams{}, TileRegion{0, 1, 0, 0}.coords(), 1);
    EXPECT_NE(paper[0].content_hash(), adaptive[0].content_hash());
    EXPECT_EQ(paper[0].stats.max_error_bound_m, 0.0);
    // The paper sampler keeps its budget: density × interior samples.
    const size_t interior = static_cast<size_t>(p.sampling.density * 255.0 * 255.0 + 0.5);
    EXPECT_EQ(test::run_stages(p, TileCoord{0, 0}).points.samples.size(), interior);
    for (TileCoord c : {TileCoord{0, 0}, TileCoord{7, -3}}) {
        const test::StagedTile t = test::run_stages(p, c);
        EXPECT_TRUE(t.report.valid);
    }
}

TEST(ImageMesher, BlocksMeetExactlyAndNormalsFaceUp) {
    // A synthetic 300×200 heightmap (two blocks across, one down at 256 cells).
    std::vector<float> v(300 * 200);
    for (int y = 0; y < 200; ++y)
        for (int x = 0; x < 300; ++x) v[y * 300 + x] = static_cast<float>(0.5 + 0.3 * std::sin(x * 0.05) * std::cos(y * 0.07));
    const GridView g{300, 200, v.data(), 300};
    const ImageMesh m = mesh_image(g, 0.002, 0);
    // Watertight: every edge is used by two triangles except the image outline's.
    std::map<std::pair<uint32_t, uint32_t>, int> edges;
    for (size_t k = 0; k < m.indices.size(); k += 3)
        for (int e = 0; e < 3; ++e) ++edges[{m.indices[k + e], m.indices[k + (e + 1) % 3]}];
    int open = 0;
    for (const auto& [e, n] : edges) {
        EXPECT_EQ(n, 1);
        if (!edges.count({e.second, e.first})) {
            const glm::vec3 &a = m.positions[e.first], &b = m.positions[e.second];
            const bool outline = (a.x == 0 && b.x == 0) || (a.x == 299 && b.x == 299) || (a.y == 0 && b.y == 0) || (a.y == 199 && b.y == 199);
            open += !outline;
        }
    }
    EXPECT_EQ(open, 0);
    for (size_t k = 0; k < m.indices.size(); k += 3) {
        const glm::vec3 &a = m.positions[m.indices[k]], &b = m.positions[m.indices[k + 1]], &c = m.positions[m.indices[k + 2]];
        EXPECT_GT((b.x - a.x) * (c.y - a.y) - (b.y - a.y) * (c.x - a.x), 0.0f) << "STL faces must be counter-clockwise seen from +z";
    }
}

TEST(ImageMesher, TheMeshDoesNotDependOnTheThreadCount) {
    // Blocks are meshed largest first by whichever thread is free, so the order they finish in
    // changes from run to run; the welded mesh must not. A rough 700×500 map: 88 blocks of
    // very different costs, so two threads do finish them out of order.
    std::vector<float> v(700 * 500);
    for (int y = 0; y < 500; ++y)
        for (int x = 0; x < 700; ++x) {
            const double rough = x > 400 ? 0.02 * std::sin(x * 0.9) * std::cos(y * 1.3) : 0.0;
            v[y * 700 + x] = static_cast<float>(0.5 + 0.3 * std::sin(x * 0.013) * std::cos(y * 0.011) + rough);
        }
    const GridView g{700, 500, v.data(), 700};
    const auto mesh_with = [&](int threads) {
        tbb::global_control limit(tbb::global_control::max_allowed_parallelism, threads);
        return mesh_image(g, 0.002, 0);
    };
    const ImageMesh one = mesh_with(1);
    for (int threads : {2, 4}) {
        const ImageMesh many = mesh_with(threads);
        EXPECT_EQ(many.positions, one.positions) << threads << " threads";
        EXPECT_EQ(many.indices, one.indices) << threads << " threads";
        EXPECT_EQ(many.border_vertices, one.border_vertices);
    }
    EXPECT_GT(one.indices.size() / 3, 10000u);  // the rough part is meshed finely
}

// A bound of −0 is a bound of 0: the candidate queue is keyed on the float bits of errors above
// the bound, where −0's bits would make every error look smaller than it (and the buckets huge).
TEST(ImageMesher, ANegativeZeroBoundMeshesAsZero) {
    std::vector<float> v(65 * 65);
    for (int y = 0; y < 65; ++y)
        for (int x = 0; x < 65; ++x) v[y * 65 + x] = static_cast<float>(0.5 + 0.3 * std::sin(x * 0.2) * std::cos(y * 0.15));
    const GridView g{65, 65, v.data(), 65};
    const ImageMesh zero = mesh_image(g, 0.0, 0), negative = mesh_image(g, -0.0, 0);
    EXPECT_GT(zero.indices.size(), 3u * 100);
    EXPECT_EQ(negative.indices, zero.indices);
    EXPECT_EQ(negative.positions.size(), zero.positions.size());
}
