// The field map: a global Voronoi diagram of one jittered seed per grid cell, asked anywhere
// with the same answer.
#include "world/field_map.hpp"

#include "patchwork/terrain.hpp"

#include <gtest/gtest.h>

#include <algorithm>

using namespace patchwork;

TEST(Fields, TheFieldAtAPointIsTheNearestSeedAmongAllCells) {
    const Terrain terrain{WorldParams{}};
    const FieldMap map(terrain);
    // Brute force over a wide window of cells: the 3×3 rule must agree everywhere.
    for (int64_t k = 0; k < 400; ++k) {
        const SamplePos p{k * 37 - 7000, k * 53 - 9000, (k % 7) / 7.0, (k % 5) / 5.0};
        const int64_t cx = FieldMap::floor_div(p.ix, map.cell_samples()), cz = FieldMap::floor_div(p.iz, map.cell_samples());
        double best = 1e300;
        for (int64_t dz = -3; dz <= 3; ++dz)
            for (int64_t dx = -3; dx <= 3; ++dx) best = std::min(best, FieldMap::distance2(p, map.seed({cx + dx, cz + dz})));
        EXPECT_EQ(FieldMap::distance2(p, map.seed(map.field_at(p))), best);
    }
}

// field_at skips the neighbour cells whose seeds cannot come near enough: the field it returns
// must still be the full search's, the tie rule included, wherever a point lies in its cell.
// Jitter 0 puts every seed at its cell's centre, so points on the cells' boundaries tie between
// two seeds and their corners between four; 0.5 lets seeds reach the edges of the band.
TEST(Fields, FieldAtFindsTheNearestSeedWithTiesToTheSmallerCellForEveryJitter) {
    for (const double jitter : {0.0, 0.25, 0.45, 0.5}) {
        for (const double cell_m : {8.0, 20.0, 64.0}) {
            WorldParams params;
            params.fields.jitter = jitter;
            params.fields.cell_size_m = cell_m;
            const Terrain terrain{params};
            const FieldMap map(terrain);
            const int64_t n = map.cell_samples();
            int ties = 0;
            for (int64_t cell = -3; cell <= 3; ++cell)
                for (int64_t a = 0; a <= 2 * n; ++a)
                    for (int64_t b = 0; b <= 2 * n; ++b) {
                        // Half-sample steps over a 2×2 block of cells.
                        const SamplePos p{cell * n + a / 2, -cell * n + b / 2, (a % 2) * 0.5, (b % 2) * 0.5};
                        const int64_t cx = FieldMap::floor_div(p.ix, n), cz = FieldMap::floor_div(p.iz, n);
                        FieldId best{0, 0};
                        double best_d = 1e300;
                        int at_best = 0;
                        for (int64_t dz = -2; dz <= 2; ++dz)
                            for (int64_t dx = -2; dx <= 2; ++dx) {
                                const FieldId f{cx + dx, cz + dz};
                                const double d = FieldMap::distance2(p, map.seed(f));
                                if (d < best_d) best_d = d, best = f, at_best = 1;
                                else if (d == best_d) {
                                    ++at_best;
                                    if (FieldId{f.cz, f.cx} < FieldId{best.cz, best.cx}) best = f;
                                }
                            }
                        ties += at_best > 1;
                        const FieldId got = map.field_at(p);
                        ASSERT_TRUE(got == best) << "jitter " << jitter << ", cell " << cell_m << " m, point (" << p.ix << "+"
                                                 << p.fx << ", " << p.iz << "+" << p.fz << "): cell (" << got.cx << ", " << got.cz
                                                 << ") instead of (" << best.cx << ", " << best.cz << ")";
                    }
            if (jitter == 0.0) {
                EXPECT_GT(ties, 0) << "cell " << cell_m << " m: the tie rule was never exercised";
            }
        }
    }
}
