// Deterministic math for everything that decides tile content.
//
// libm's pow/exp/log are not guaranteed to round the same on every CPU or library build (glibc
// picks FMA variants at run time), so tile content never calls them (DESIGN.md §2). These
// versions use only +, -, *, /, sqrt and exact exponent manipulation (frexp/ldexp), each of
// which IEEE 754 rounds the same everywhere; the build uses -ffp-contract=off so no FMA is
// fused in behind our back. Accuracy is ~1e-15 relative, far below what a terrain needs.
#pragma once

#include <bit>
#include <cstdint>

namespace patchwork {

/// c[0] x^(N-1) + ... + c[N-1] by Horner's rule, highest power first: x * c[0] + c[1], then
/// p * x + c[k]. N >= 2; the loop is unrolled (always inlined, N a constant).
template <int N>
[[gnu::always_inline]] inline double det_horner(double x, const double (&c)[N]) {
    double p = x * c[0] + c[1];
    for (int k = 2; k < N; ++k) p = p * x + c[k];
    return p;
}

/// The series of det_log2 and det_exp2. The terrain's shape kernel evaluates the same
/// coefficients on vectors, several at a time (shape_kernel.cpp's horner: det_horner's
/// operations in its order on each lane), so the same bits per lane.
/// ln(m) = 2 atanh(s) with s = (m - 1) / (m + 1), |s| < 0.1716: the odd series to s^17 leaves an
/// error below 2e-16 (the first dropped term is s^19/19); kDetLogSeries is its polynomial in
/// s^2. ln(2^f) = f ln 2 = y, |y| <= 0.347: e^y by its Taylor series to y^12 (the first dropped
/// term is below 2e-16), kDetExpSeries.
inline constexpr double kDetLogSeries[] = {1.0 / 17.0, 1.0 / 15.0, 1.0 / 13.0, 1.0 / 11.0, 1.0 / 9.0,
                                           1.0 / 7.0,  1.0 / 5.0,  1.0 / 3.0,  1.0};
inline constexpr double kDetExpSeries[] = {1.0 / 479001600.0, 1.0 / 39916800.0, 1.0 / 3628800.0,  // 1/12!, 1/11!, 1/10!
                                           1.0 / 362880.0,    1.0 / 40320.0,    1.0 / 5040.0,
                                           1.0 / 720.0,       1.0 / 120.0,      1.0 / 24.0,
                                           1.0 / 6.0,         0.5,              1.0,
                                           1.0};
[[gnu::always_inline]] inline double det_log_series(double s2) { return det_horner(s2, kDetLogSeries); }
[[gnu::always_inline]] inline double det_exp_series(double y) { return det_horner(y, kDetExpSeries); }
inline constexpr double kDetTwoOverLn2 = 2.88539008177792681472;
inline constexpr double kDetLn2 = 0.69314718055994530942;

/// log2(m * 2^e) for m in [0.5, 1): where every det_log2 path ends. Branch-free.
inline double det_log2_parts(double m, int64_t e) {
    // Move m into [sqrt(1/2), sqrt(2)) so |s| is small.
    const bool low = m < 0.70710678118654752440;
    m = low ? m * 2.0 : m;
    e = low ? e - 1 : e;
    const double s = (m - 1.0) / (m + 1.0);
    return static_cast<double>(e) + s * det_log_series(s * s) * kDetTwoOverLn2;
}

/// log2(x) for a normal x > 0: m and e read off the bits (what frexp returns).
inline double det_log2_normal(double x) {
    const uint64_t bits = std::bit_cast<uint64_t>(x);
    const int64_t e = static_cast<int64_t>((bits >> 52) & 0x7ff) - 1022;
    const double m = std::bit_cast<double>((bits & 0x000fffffffffffffull) | (uint64_t{1022} << 52));
    return det_log2_parts(m, e);
}

/// 2^x = 2^n * 2^f with n = floor(x + 0.5), f in [-0.5, 0.5]: returns 2^f and sets n.
inline double det_exp2_parts(double x, double& n) {
    // floor(x + 0.5), exactly for |x| < 2^62: truncation, then a step down below zero.
    const double t = x + 0.5;
    const double truncated = static_cast<double>(static_cast<int64_t>(t));
    n = truncated > t ? truncated - 1.0 : truncated;
    return det_exp_series((x - n) * kDetLn2);
}

/// 2^x for |x| <= 1000: 2^f times the power of two, built from its bits (the product of a
/// number in [0.7, 1.42] and a normal power of two is exact, as ldexp's is). Branch-free.
inline double det_exp2_moderate(double x) {
    double n = 0.0;
    const double p = det_exp2_parts(x, n);
    return p * std::bit_cast<double>(static_cast<uint64_t>(static_cast<int64_t>(n) + 1023) << 52);
}

/// log2(x) for x > 0. Returns -1e300 for x <= 0 (callers clamp first).
double det_log2(double x);

/// 2^x for any finite x (underflows to 0, overflows to +inf).
double det_exp2(double x);

/// x^y for x >= 0 and finite y; 0^y = 0 for y > 0, and x^0 = 1.
double det_pow(double x, double y);

/// Clamps x to [0, 1].
constexpr double clamp01(double x) { return x < 0.0 ? 0.0 : (x > 1.0 ? 1.0 : x); }

/// Hermite smoothstep: 0 at edge0, 1 at edge1, C1 in between. edge0 != edge1.
constexpr double smoothstep(double edge0, double edge1, double x) {
    const double t = clamp01((x - edge0) / (edge1 - edge0));
    return t * t * (3.0 - 2.0 * t);
}

/// Linear interpolation a + t (b - a).
constexpr double lerp(double a, double b, double t) { return a + t * (b - a); }

} // namespace patchwork
