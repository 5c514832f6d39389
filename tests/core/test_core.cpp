// patchwork::core: the counter-based hash, the deterministic math that stands in for libm, and
// the run-time choice of SIMD kernels.
#include "core/det_math.hpp"
#include "core/simd_level.hpp"
#include "patchwork/error.hpp"
#include "patchwork/hash.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>

using namespace patchwork;

TEST(Hashing, HashesDependOnEveryInput) {
    const uint64_t base = hash_coords(1, HashPurpose::InteriorSample, 2, 3);
    EXPECT_NE(base, hash_coords(2, HashPurpose::InteriorSample, 2, 3));
    EXPECT_NE(base, hash_coords(1, HashPurpose::EdgeSample, 2, 3));
    EXPECT_NE(base, hash_coords(1, HashPurpose::InteriorSample, 3, 2));
    EXPECT_NE(base, hash_coords(1, HashPurpose::InteriorSample, 2, 3, 1));
    const char text[] = "patchwork";
    EXPECT_NE(hash_bytes(text, 9), hash_bytes(text, 8));
    EXPECT_EQ(hash_bytes(text, 9), hash_bytes(text, 9));
}

TEST(DeterministicMath, PowLogExpAgreeWithLibmToNearFullPrecision) {
    for (double x = 0.001; x < 1.0; x += 0.00731)
        for (double y : {0.25, 0.5, 1.7, 2.2, 3.0, 8.0})
            EXPECT_NEAR(det_pow(x, y), std::pow(x, y), 1e-13 * std::pow(x, y) + 1e-300) << x << "^" << y;
    for (double x : {1e-300, 0.3, 1.0, 7.5, 1e300}) EXPECT_NEAR(det_log2(x), std::log2(x), 1e-12 * std::max(1.0, std::abs(std::log2(x))));
    for (double x : {-1000.0, -3.3, 0.0, 0.5, 10.25, 1000.0}) EXPECT_NEAR(det_exp2(x), std::exp2(x), 1e-14 * std::exp2(x));
    EXPECT_EQ(det_pow(0.0, 2.0), 0.0);
    EXPECT_EQ(det_pow(0.5, 0.0), 1.0);
}

TEST(SimdLevel, OnlyInstructionSetsThisCpuHasCanBeChosen) {
    const std::vector<SimdLevel> ok = supported_simd_levels();
    ASSERT_FALSE(ok.empty());
    EXPECT_EQ(ok.front(), SimdLevel::Baseline);
    for (SimdLevel level : {SimdLevel::Baseline, SimdLevel::Avx2, SimdLevel::Avx512}) {
        const bool supported = std::find(ok.begin(), ok.end(), level) != ok.end();
        const SimdLevel best = simd_level();
        if (supported) {
            EXPECT_NO_THROW(set_simd_level(level));
        } else {
            EXPECT_THROW(set_simd_level(level), patchwork::Error);
        }
        set_simd_level(best);
    }
}
