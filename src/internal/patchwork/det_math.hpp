// Deterministic math for everything that decides tile content.
//
// libm's pow/exp/log are not guaranteed to round the same on every CPU or library build (glibc
// picks FMA variants at run time), so tile content never calls them (DESIGN.md §2). These
// versions use only +, -, *, /, sqrt and exact exponent manipulation (frexp/ldexp), each of
// which IEEE 754 rounds the same everywhere; the build uses -ffp-contract=off so no FMA is
// fused in behind our back. Accuracy is ~1e-15 relative, far below what a terrain needs.
#pragma once

namespace patchwork {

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
