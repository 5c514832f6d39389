// The height function: batch path == scalar path bit for bit, the vectorised power, precision
// far from the origin.
#include "core/det_math.hpp"
#include "patchwork/error.hpp"
#include "world/terrain_scratch.hpp"
#include "patchwork/noise.hpp"
#include "world/shape_kernel.hpp"
#include "core/simd_level.hpp"
#include "patchwork/terrain.hpp"

#include "support/test_support.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <bit>
#include <cstdio>
#include <cmath>

using namespace patchwork;

namespace {

void expect_batch_matches_scalar(const Terrain& terrain, int64_t ix0, int64_t iz0, int n) {
    TerrainScratch scratch;
    std::vector<float> grid(static_cast<size_t>(n) * n);
    terrain.height_grid(ix0, iz0, n, n, grid.data(), scratch);
    int mismatches = 0;
    for (int i = 0; i < n; ++i)
        for (int j = 0; j < n; ++j) {
            const float scalar = static_cast<float>(terrain.height_at_sample(ix0 + j, iz0 + i));
            if (std::bit_cast<uint32_t>(scalar) != std::bit_cast<uint32_t>(grid[static_cast<size_t>(i) * n + j])) ++mismatches;
        }
    EXPECT_EQ(mismatches, 0) << "at (" << ix0 << ", " << iz0 << ")";
}

// test::for_each_simd_level, with the level named in every failure.
template <class Check>
void for_each_simd_level(Check check) {
    test::for_each_simd_level([&](SimdLevel level) {
        SCOPED_TRACE(simd_level_name(level));
        check();
    });
}

} // namespace

TEST(HeightFunction, BatchGridGivesTheSameBitsAsTheScalarPathWithEveryInstructionSet) {
    std::printf("instruction sets checked:");
    for (SimdLevel level : supported_simd_levels()) std::printf(" %s", simd_level_name(level));
    std::printf("\n");
    for_each_simd_level([] {
        const Terrain terrain{WorldParams{}};
        expect_batch_matches_scalar(terrain, -37, 11, 97);
        expect_batch_matches_scalar(terrain, -6 * 256 - 1, -5 * 256 - 1, 259);  // a mountain tile with its apron
        expect_batch_matches_scalar(terrain, int64_t{2147483645} * 256, int64_t{-2147483647} * 256 - 5, 97);
        const Terrain small{test::small_world()};
        expect_batch_matches_scalar(small, 1000, -1000, 70);
    });
}

// One scratch through a run of calls that differ in step, columns (down to one, as the border
// stage's coarser edges along z ask), rows, the fBm's frequencies and the octaves summed: every
// call gives Fbm::at's bits, whatever the scratch last held.
TEST(HeightFunction, FbmGridMatchesFbmAtForEveryOctaveAndStepWithEveryInstructionSet) {
    for_each_simd_level([] {
        const Fbm fbm(99, HashPurpose::DetailGradient, 6, 37.5, 81.0, 2.1, 0.55);
        const Fbm other(99, HashPurpose::DetailGradient, 6, 23.0, 81.0, 2.1, 0.55);  // other x frequencies
        FbmScratch scratch;
        struct Call {
            const Fbm* f;
            int64_t ix0, iz0, step;
            int nx, octaves;
        };
        const Call calls[] = {{&fbm, -20, 7, 1, 53, 6}, {&fbm, -20, 47, 1, 53, 6}, {&fbm, -20, 7, 4, 53, 0},
                              {&other, -20, 7, 4, 53, 0}, {&other, -20, 7, 4, 53, 2}, {&fbm, -20, 7, 4, 53, 0},
                              {&fbm, -21, 7, 4, 53, 0}, {&fbm, -21, 7, 4, 31, 0}, {&fbm, 5, -3, 1, 53, 1}, {&other, 5, -3, 2, 19, 1},
                              {&fbm, -20, 7, 1, 1, 6}, {&other, 5, -3, 4, 1, 0}, {&fbm, 9, 11, 2, 1, 1}};
        for (const Call& c : calls) {
            const int octaves = c.octaves ? c.octaves : c.f->octaves_for_step(c.step);
            std::vector<double> out(static_cast<size_t>(c.nx) * 40);
            c.f->grid(c.ix0, c.iz0, c.nx, 40, c.step, octaves, out.data(), scratch);
            for (int i = 0; i < 40; ++i)
                for (int j = 0; j < c.nx; ++j)
                    ASSERT_EQ(std::bit_cast<uint64_t>(out[static_cast<size_t>(i) * c.nx + j]),
                              std::bit_cast<uint64_t>(c.f->at({c.ix0 + j * c.step, c.iz0 + i * c.step, 0.0, 0.0}, octaves)))
                        << "step " << c.step << ", columns from " << c.ix0 << ", " << octaves << " octaves, at " << j << ", " << i;
        }
    });
}

// The shape kernels' power function against det_pow, bit for bit, where the terrain uses it:
// 0, 1, both ends of [2^-54, 1], the multiples of 2^-54 near them, powers of two, and a
// deterministic spread of values, for exponents across [0.25, 8].
TEST(HeightFunction, TheVectorisedPowerIsDetPowToTheBitWithEveryInstructionSet) {
    std::vector<double> x = {0.0, 1.0, 0x1p-54, 0x1p-53, 3 * 0x1p-54, 0.5, 0.25, 1.0 - 0x1p-53, 0.70710678118654752440,
                             0.7071067811865476, 0.9999};
    for (int k = 1; k <= 54; ++k) x.push_back(std::ldexp(1.0, -k));
    for (uint64_t k = 0; k < 20000; ++k) x.push_back(static_cast<double>(hash_coords(7, HashPurpose::DetailGradient, k) >> 11) * 0x1p-53);
    for (uint64_t k = 1; k < 200; ++k) x.push_back(static_cast<double>(k) * 0x1p-54);
    std::vector<double> out(x.size());
    for_each_simd_level([&] {
        for (double y : {0.25, 1.0, 2.2, 3.7, 8.0}) {
            det_pow_strip(x.size(), x.data(), y, out.data());
            int mismatches = 0;
            for (size_t k = 0; k < x.size(); ++k)
                if (std::bit_cast<uint64_t>(out[k]) != std::bit_cast<uint64_t>(det_pow(x[k], y))) ++mismatches;
            EXPECT_EQ(mismatches, 0) << "y = " << y;
        }
    });
}

// The five-point stencil of central differences (scatter, the farmland rule) against five
// scalar calls, bit for bit: fractional positions, negative and far coordinates, and a world so
// coarse (512 m samples, 16 m noise) that its first octave spans several cells between
// neighbouring samples (the general path).
TEST(HeightFunction, TheCrossStencilGivesHeightAtsBitsAtEachOfItsFivePositions) {
    WorldParams coarse;
    coarse.tile.size_m = 4096.0;
    coarse.tile.samples = 9;
    coarse.noise.wavelength_m = 16.0;
    const Terrain terrains[] = {Terrain{WorldParams{}}, Terrain{test::small_world()}, Terrain{coarse}};
    const auto bits = [](double v) { return std::bit_cast<uint64_t>(v); };
    int checked = 0;
    for (const Terrain& terrain : terrains)
        for (uint64_t k = 0; k < 500; ++k) {
            const uint64_t h = hash_coords(5, HashPurpose::DetailGradient, static_cast<int64_t>(k));
            const int64_t span = k % 3 == 0 ? int64_t{1} << 40 : 5000;
            const SamplePos p{static_cast<int64_t>(h % (2 * static_cast<uint64_t>(span))) - span,
                              static_cast<int64_t>((h >> 20) % (2 * static_cast<uint64_t>(span))) - span,
                              k % 4 == 0 ? 0.0 : static_cast<double>(h >> 53) * 0x1p-11, static_cast<double>((h >> 7) & 2047) * 0x1p-11};
            const Terrain::Cross c = terrain.height_cross(p);
            ASSERT_EQ(bits(c.centre), bits(terrain.height_at(p))) << k;
            ASSERT_EQ(bits(c.x_minus), bits(terrain.height_at({p.ix - 1, p.iz, p.fx, p.fz}))) << k;
            ASSERT_EQ(bits(c.x_plus), bits(terrain.height_at({p.ix + 1, p.iz, p.fx, p.fz}))) << k;
            ASSERT_EQ(bits(c.z_minus), bits(terrain.height_at({p.ix, p.iz - 1, p.fx, p.fz}))) << k;
            ASSERT_EQ(bits(c.z_plus), bits(terrain.height_at({p.ix, p.iz + 1, p.fx, p.fz}))) << k;
            ++checked;
        }
    EXPECT_EQ(checked, 1500);
}

TEST(HeightFunction, FarFromTheOriginTheTerrainIsAsDetailedAsAtTheOrigin) {
    // Same statistics of sample-to-sample differences near and far: no precision staircase.
    const Terrain terrain{WorldParams{}};
    auto roughness = [&](int64_t ix0, int64_t iz0) {
        double sum = 0.0;
        int zero = 0;
        for (int k = 0; k < 2000; ++k) {
            const double a = terrain.height_at_sample(ix0 + k, iz0), b = terrain.height_at_sample(ix0 + k + 1, iz0);
            sum += std::abs(b - a);
            zero += a == b;
        }
        return std::pair(sum / 2000.0, zero);
    };
    const auto [near_r, near_zero] = roughness(0, 0);
    const auto [far_r, far_zero] = roughness(int64_t{2147483647} * 256, int64_t{-2147483647} * 256);
    EXPECT_GT(near_r, 0.0);
    EXPECT_GT(far_r, 0.0);
    EXPECT_LT(near_zero, 50);
    EXPECT_LT(far_zero, 50);
}

TEST(HeightFunction, FractionalPositionsInterpolateBetweenSamples) {
    const Terrain terrain{WorldParams{}};
    const double a = terrain.height_at({100, 200, 0.0, 0.0});
    const double mid = terrain.height_at({100, 200, 0.5, 0.0});
    const double b = terrain.height_at({101, 200, 0.0, 0.0});
    EXPECT_LE(std::abs(mid - 0.5 * (a + b)), std::abs(b - a) + 0.05);
}

// The embedder's query: a height at a point in metres is the height function at that point's
// sample position, on and between samples, near the origin and far from it.
TEST(HeightFunction, AHeightInMetresIsTheHeightAtThatPointsSamplePosition) {
    const WorldParams p;
    const Terrain terrain(p);
    const double s = p.sample_spacing_m();
    for (int64_t i : {int64_t{0}, int64_t{-7}, int64_t{513}, int64_t{1} << 40})
        for (int64_t j : {int64_t{0}, int64_t{3}, -(int64_t{1} << 38)}) {
            const double x = static_cast<double>(i) * s, z = static_cast<double>(j) * s;
            EXPECT_EQ(std::bit_cast<uint64_t>(terrain.height_at_m(x, z)), std::bit_cast<uint64_t>(terrain.height_at_sample(i, j)))
                << "sample (" << i << ", " << j << ")";
            const SamplePos at = terrain.sample_at_m(x + 0.25 * s, z + 0.5 * s);
            EXPECT_EQ(at.ix, i);
            EXPECT_EQ(at.iz, j);
            EXPECT_NEAR(at.fx, 0.25, 1e-6);
            EXPECT_NEAR(at.fz, 0.5, 1e-6);
            EXPECT_EQ(terrain.height_at_m(x + 0.25 * s, z + 0.5 * s), terrain.height_at(at));
        }
    // A negative position rounds down, as the lattice does.
    EXPECT_EQ(terrain.sample_at_m(-0.5 * s, 0.0).ix, -1);
}

// The biome weights are the blend the height used: in [0, 1], summing to 1; all water where
// the ground is the seabed far below the water, and the three biomes all present in the world.
TEST(HeightFunction, TheBiomeWeightsAreTheBlendTheHeightUsed) {
    const WorldParams p;
    const Terrain terrain(p);
    double seen[3] = {0.0, 0.0, 0.0};
    for (int k = 0; k < 4000; ++k) {
        const double x = (k % 63) * 613.0 - 20000.0, z = (k / 63) * 587.0 - 19000.0;
        const Terrain::BiomeWeights w = terrain.biome_at_m(x, z);
        for (double v : {w.water, w.hills, w.mountains}) {
            EXPECT_GE(v, 0.0);
            EXPECT_LE(v, 1.0);
        }
        EXPECT_NEAR(w.water + w.hills + w.mountains, 1.0, 1e-12);
        seen[0] = std::max(seen[0], w.water), seen[1] = std::max(seen[1], w.hills), seen[2] = std::max(seen[2], w.mountains);
        const double h = terrain.height_at_m(x, z);
        // All water: the seabed, at least 0.4 of the sea depth below the water level.
        if (w.water == 1.0) EXPECT_LE(h, p.water.level_m - 0.4 * p.terrain.sea_depth_m * p.scale.y + 1e-9) << x << ", " << z;
        // No water at all: land, at least land_base above it.
        if (w.water == 0.0) EXPECT_GE(h, p.water.level_m + p.terrain.land_base_m * p.scale.y - 1e-9) << x << ", " << z;
    }
    EXPECT_EQ(seen[0], 1.0) << "open water somewhere in 40 km";
    EXPECT_EQ(seen[1], 1.0) << "pure hills somewhere";
    EXPECT_GT(seen[2], 0.99) << "mountains somewhere";
}
