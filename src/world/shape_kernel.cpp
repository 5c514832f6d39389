// Terrain::shape over strips, in GCC vector types (vector_size) of 2, 4 or 8 doubles, compiled
// once per instruction set (simd_level.hpp). Each lane does the scalar path's operations in its
// order, so the results are its bits; tests/test_noise.cpp compares the two on every level.
//
// The scalar path computes the mountains' power only where the mountain weight is above 0; here
// every lane of a vector with such a sample computes it and the weight selects it, which is the
// same value; a vector without one skips it. det_pow(e, y) is
// spelled out for what reaches it: e is 0 or in [2^-54, 1] (0.5 plus a double, clamped: by
// Sterbenz's lemma the sum is exact below 0.5, a multiple of 2^-54), y in [0.25, 8], so
// |y log2 e| <= 432 and det_pow takes det_log2's normal path and det_exp2's moderate one. The
// three operations det_math does with the exponent's bits are done on the lanes' bits: frexp
// (mask and shift), floor (rounding by the 2^52 + 2^51 trick, exact below 2^51, then a step
// down where it rounded up) and the power of two (its exponent field from the integer).
// The lane helpers below (and det_math's series, instantiated for vectors) take and return
// vectors wider than the baseline's registers; they are always inlined into the functions
// compiled for the instruction set that has them, so the calling convention GCC warns about
// never applies.
#pragma GCC diagnostic ignored "-Wpsabi"

#include "patchwork/shape_kernel.hpp"

#include "patchwork/det_math.hpp"
#include "patchwork/simd_level.hpp"
#include "patchwork/vector_lanes.hpp"

#include <cstdint>

namespace patchwork {

namespace {

template <int W>
[[gnu::always_inline]] inline typename Lanes<W>::d clamp01(typename Lanes<W>::d x) {
    using D = typename Lanes<W>::d;
    const D zero = splat<W>(0.0), one = splat<W>(1.0);
    return x < zero ? zero : (x > one ? one : x);
}

template <int W>
[[gnu::always_inline]] inline typename Lanes<W>::d smoothstep(double edge0, double edge1, typename Lanes<W>::d x) {
    const typename Lanes<W>::d t = clamp01<W>((x - edge0) / (edge1 - edge0));
    return t * t * (3.0 - 2.0 * t);
}

// Integral doubles of magnitude below 2^51 and int64 lanes, both ways, exactly.
constexpr double kMagic = 6755399441055744.0;  // 2^52 + 2^51
template <int W>
[[gnu::always_inline]] inline typename Lanes<W>::d to_double(typename Lanes<W>::i v) {
    using D = typename Lanes<W>::d;
    using I = typename Lanes<W>::i;
    const I magic_bits = (I)splat<W>(kMagic);
    return (D)(v + magic_bits) - kMagic;
}

template <int W>
[[gnu::always_inline]] inline typename Lanes<W>::d pow_unit(typename Lanes<W>::d e, double y) {
    using D = typename Lanes<W>::d;
    using I = typename Lanes<W>::i;
    // det_log2_normal of e (1 where e is 0: selected away by the caller).
    const D safe = e > 0.0 ? e : splat<W>(1.0);
    const I bits = (I)safe;
    I ex = ((bits >> 52) & 0x7ff) - 1022;
    D m = (D)((bits & 0x000fffffffffffffLL) | (int64_t{1022} << 52));
    // det_log2_parts.
    const I low = m < 0.70710678118654752440;
    const D doubled = m * 2.0;
    m = low ? doubled : m;
    ex = low ? ex - 1 : ex;
    const D s = (m - 1.0) / (m + 1.0);
    const D log2e = to_double<W>(ex) + s * det_log_series(s * s) * kDetTwoOverLn2;
    // det_exp2_moderate of y * log2e: n = floor(x + 0.5), the series of 2^f, 2^n from bits.
    const D x = y * log2e;
    const D t = x + 0.5;
    const D nearest = (t + kMagic) - kMagic;
    const D below = nearest - 1.0;
    const D n = nearest > t ? below : nearest;
    const D q = det_exp_series((x - n) * kDetLn2);
    // n + 1023 is in [590, 1456]: added to 2^52 + 2^51 it is the low bits of the mantissa.
    const I biased = ((I)(n + 1023.0 + kMagic)) & 0xfff;
    const D power = q * (D)(biased << 52);
    // det_pow's cases: 0 for e = 0, 1 for e = 1.
    return e > 0.0 ? (e == 1.0 ? splat<W>(1.0) : power) : splat<W>(0.0);
}

// Whether any lane of a comparison's mask is set.
template <int W>
[[gnu::always_inline]] inline bool any_lane(typename Lanes<W>::i mask) {
    int64_t r = 0;
    for (int k = 0; k < W; ++k) r |= mask[k];
    return r != 0;
}

template <int W>
[[gnu::always_inline]] inline typename Lanes<W>::d shape_lanes(const ShapeConstants& c, typename Lanes<W>::d detail,
                                                                typename Lanes<W>::d biome) {
    using D = typename Lanes<W>::d;
    const D e = clamp01<W>(0.5 + c.detail_scale * detail);
    const D b = clamp01<W>(0.5 + c.biome_scale * biome);
    const D hills = c.hill_height_m * e;
    const D wm = smoothstep<W>(c.mountain_lo, c.mountain_hi, b);
    // The power (two thirds of the shape's arithmetic) only for vectors with mountain ground:
    // most of the world has none.
    const typename Lanes<W>::i on_mountains = wm > 0.0;
    D mountains = splat<W>(0.0);
    if (any_lane<W>(on_mountains)) mountains = on_mountains ? c.mountain_height_m * pow_unit<W>(e, c.redistribution) : mountains;
    const D land = c.land_base_m + (hills + wm * (mountains - hills));
    const D ws = smoothstep<W>(c.water_lo, c.water_hi, b);
    const D seabed = -c.sea_depth_m * (0.4 + 0.6 * (1.0 - e));
    return c.water_level_m + c.scale_y * (seabed + ws * (land - seabed));
}

template <int W>
[[gnu::always_inline]] inline void strip(const ShapeConstants& c, size_t n, const double* detail, const double* biome, float* out) {
    using D = typename Lanes<W>::d;
    using F = typename Lanes<W>::f;
    using DU = typename Lanes<W>::du;
    using FU = typename Lanes<W>::fu;
    size_t k = 0;
    for (; k + W <= n; k += W) {
        const D d = *reinterpret_cast<const DU*>(detail + k);
        const D b = *reinterpret_cast<const DU*>(biome + k);
        *reinterpret_cast<FU*>(out + k) = __builtin_convertvector(shape_lanes<W>(c, d, b), F);
    }
    if (k == n) return;
    // The last samples in a vector padded with zeros (any value would do: lanes do not mix).
    double d[W] = {}, b[W] = {};
    float h[W];
    for (size_t j = 0; k + j < n; ++j) d[j] = detail[k + j], b[j] = biome[k + j];
    *reinterpret_cast<FU*>(h) = __builtin_convertvector(shape_lanes<W>(c, *reinterpret_cast<const DU*>(d), *reinterpret_cast<const DU*>(b)), F);
    for (size_t j = 0; k + j < n; ++j) out[k + j] = h[j];
}

template <int W>
[[gnu::always_inline]] inline void pow_strip(size_t n, const double* x, double y, double* out) {
    using DU = typename Lanes<W>::du;
    size_t k = 0;
    for (; k + W <= n; k += W) *reinterpret_cast<DU*>(out + k) = pow_unit<W>(*reinterpret_cast<const DU*>(x + k), y);
    for (; k < n; ++k) {
        double in[W] = {}, r[W];
        in[0] = x[k];
        *reinterpret_cast<DU*>(r) = pow_unit<W>(*reinterpret_cast<const DU*>(in), y);
        out[k] = r[0];
    }
}

void strip_baseline(const ShapeConstants& c, size_t n, const double* detail, const double* biome, float* out) {
    strip<2>(c, n, detail, biome, out);
}
void pow_baseline(size_t n, const double* x, double y, double* out) { pow_strip<2>(n, x, y, out); }
#if defined(PATCHWORK_SIMD_X86)
PATCHWORK_TARGET_AVX2 void strip_avx2(const ShapeConstants& c, size_t n, const double* detail, const double* biome, float* out) {
    strip<4>(c, n, detail, biome, out);
}
PATCHWORK_TARGET_AVX2 void pow_avx2(size_t n, const double* x, double y, double* out) { pow_strip<4>(n, x, y, out); }
PATCHWORK_TARGET_AVX512 void pow_avx512(size_t n, const double* x, double y, double* out) {
    pow_strip<8>(n, x, y, out);
}
PATCHWORK_TARGET_AVX512 void strip_avx512(const ShapeConstants& c, size_t n, const double* detail, const double* biome,
                                          float* out) {
    strip<8>(c, n, detail, biome, out);
}
#endif

} // namespace

void shape_strip(const ShapeConstants& c, size_t n, const double* detail, const double* biome, float* out) {
#if defined(PATCHWORK_SIMD_X86)
    switch (simd_level()) {
    case SimdLevel::Avx512: return strip_avx512(c, n, detail, biome, out);
    case SimdLevel::Avx2: return strip_avx2(c, n, detail, biome, out);
    case SimdLevel::Baseline: break;
    }
#endif
    strip_baseline(c, n, detail, biome, out);
}

void det_pow_strip(size_t n, const double* x, double y, double* out) {
#if defined(PATCHWORK_SIMD_X86)
    switch (simd_level()) {
    case SimdLevel::Avx512: return pow_avx512(n, x, y, out);
    case SimdLevel::Avx2: return pow_avx2(n, x, y, out);
    case SimdLevel::Baseline: break;
    }
#endif
    pow_baseline(n, x, y, out);
}

} // namespace patchwork
