#include "patchwork/det_math.hpp"

#include <bit>
#include <cmath>
#include <cstdint>

namespace patchwork {

double det_log2(double x) {
    if (!(x > 0.0)) return -1e300;
    // x = m * 2^e with m in [0.5, 1); move m into [sqrt(1/2), sqrt(2)) so |s| below is small.
    // For a normal x, m and e are read off its bits (what frexp returns, without the call:
    // this is the terrain's hottest function on mountain ground).
    int e = 0;
    double m = 0.0;
    const uint64_t bits = std::bit_cast<uint64_t>(x);
    const int biased = static_cast<int>((bits >> 52) & 0x7ff);
    if (biased != 0 && biased != 0x7ff) {
        e = biased - 1022;
        m = std::bit_cast<double>((bits & 0x000fffffffffffffull) | (uint64_t{1022} << 52));
    } else {
        m = std::frexp(x, &e);  // subnormal or infinite
    }
    if (m < 0.70710678118654752440) {
        m *= 2.0;
        e -= 1;
    }
    // ln(m) = 2 atanh(s), s = (m - 1) / (m + 1), |s| < 0.1716: the odd series to s^17 leaves
    // an error below 2e-16 (the first dropped term is s^19/19). Horner form, fixed order.
    const double s = (m - 1.0) / (m + 1.0);
    const double s2 = s * s;
    double p = 1.0 / 17.0;
    p = p * s2 + 1.0 / 15.0;
    p = p * s2 + 1.0 / 13.0;
    p = p * s2 + 1.0 / 11.0;
    p = p * s2 + 1.0 / 9.0;
    p = p * s2 + 1.0 / 7.0;
    p = p * s2 + 1.0 / 5.0;
    p = p * s2 + 1.0 / 3.0;
    p = p * s2 + 1.0;
    constexpr double kTwoOverLn2 = 2.88539008177792681472;
    return static_cast<double>(e) + s * p * kTwoOverLn2;
}

double det_exp2(double x) {
    if (x > 1100.0) return HUGE_VAL;
    if (x < -1100.0) return 0.0;
    // x = n + f with n an integer and f in [-0.5, 0.5]; 2^f = e^(f ln 2) by its Taylor series
    // to y^12 (|y| <= 0.347: the first dropped term is below 2e-16); 2^n is exact via ldexp.
    // n = floor(x + 0.5), exactly: |x + 0.5| < 2^63, so truncation then a step down below zero.
    const double t = x + 0.5;
    double n = static_cast<double>(static_cast<int64_t>(t));
    if (n > t) n -= 1.0;
    const double f = x - n;
    constexpr double kLn2 = 0.69314718055994530942;
    const double y = f * kLn2;
    double p = 1.0 / 479001600.0;       // 1/12!
    p = p * y + 1.0 / 39916800.0;       // 1/11!
    p = p * y + 1.0 / 3628800.0;
    p = p * y + 1.0 / 362880.0;
    p = p * y + 1.0 / 40320.0;
    p = p * y + 1.0 / 5040.0;
    p = p * y + 1.0 / 720.0;
    p = p * y + 1.0 / 120.0;
    p = p * y + 1.0 / 24.0;
    p = p * y + 1.0 / 6.0;
    p = p * y + 0.5;
    p = p * y + 1.0;
    p = p * y + 1.0;
    // p * 2^n: with p in [0.7, 1.42] the product is normal for n in [-1021, 1022], where
    // multiplying by the power of two is exact, as ldexp is.
    const int k = static_cast<int>(n);
    if (k >= -1021 && k <= 1022) return p * std::bit_cast<double>(static_cast<uint64_t>(k + 1023) << 52);
    return std::ldexp(p, k);
}

double det_pow(double x, double y) {
    if (y == 0.0) return 1.0;
    if (!(x > 0.0)) return 0.0;
    if (x == 1.0) return 1.0;
    return det_exp2(y * det_log2(x));
}

} // namespace patchwork
