// The height shaping in GCC vector types (vector_size) of W doubles: W = 1 for one sample (the
// scalar path, Terrain::height_at), and 2, 4 or 8 for strips, compiled once per instruction set
// (simd_level.hpp). Every width does the same operations on each lane in the same order, so every
// width gives the same bits; tests/world/test_height_function.cpp compares the batch path with
// the scalar path on every level the CPU has, and the golden table pins both.
//
// The mountains' power is computed only where some lane of a group of vectors (kGroup, taken
// together: see pow_units) has a mountain weight above 0; the weight then selects it per lane, so
// a lane without mountains gets the same value as if the power had been skipped for it.
// det_pow(e, y) is spelled out for what reaches it: e is 0 or in [2^-54, 1] (0.5 plus a double,
// clamped: by Sterbenz's lemma the sum is exact below 0.5, a multiple of 2^-54), y in [0.25, 8],
// so |y log2 e| <= 432 and det_pow takes det_log2's normal path and det_exp2's moderate one. The
// three operations det_math does with the exponent's bits are done on the lanes' bits: frexp
// (mask and shift), floor (rounding by the 2^52 + 2^51 trick, exact below 2^51, then a step
// down where it rounded up) and the power of two (its exponent field from the integer).
// The lane helpers below take and return vectors wider than the baseline's registers; they are
// always inlined into the functions compiled for the instruction set that has them, so the
// calling convention GCC warns about never applies.
#pragma GCC diagnostic ignored "-Wpsabi"

#include "world/shape_kernel.hpp"

#include "core/det_math.hpp"
#include "core/simd_level.hpp"
#include "core/vector_lanes.hpp"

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

// c[0] x^(K-1) + ... + c[K-1] for N vectors, det_horner's operations in its order on each.
template <int W, int N, int K>
[[gnu::always_inline]] inline void horner(const typename Lanes<W>::d (&x)[N], const double (&c)[K], typename Lanes<W>::d (&p)[N]) {
    for (int i = 0; i < N; ++i) p[i] = x[i] * c[0] + c[1];
    for (int k = 2; k < K; ++k)
        for (int i = 0; i < N; ++i) p[i] = p[i] * x[i] + c[k];
}

// det_pow(e, y) for N vectors at once. Each statement is written for all N before the next:
// the lanes do the same operations as for one vector (the same bits), but the instruction
// stream holds N independent chains. One vector's power is two series of dependent multiplies
// and adds (~160 cycles of latency for ~180 instructions), and the core's reorder window holds
// little more than one vector's worth of them, so one at a time it waited on its own chain:
// four at once, a strip of mountain ground takes 45% less time (measured on the Zen 3 VM, AVX2).
template <int W, int N>
[[gnu::always_inline]] inline void pow_units(const typename Lanes<W>::d (&e)[N], double y, typename Lanes<W>::d (&out)[N]) {
    using D = typename Lanes<W>::d;
    using I = typename Lanes<W>::i;
    D m[N], s[N], s2[N], series[N], f[N], n[N];
    I ex[N];
    for (int i = 0; i < N; ++i) {
        // det_log2_normal of e (1 where e is 0: selected away below).
        const D safe = e[i] > 0.0 ? e[i] : splat<W>(1.0);
        const I bits = (I)safe;
        ex[i] = ((bits >> 52) & 0x7ff) - 1022;
        m[i] = (D)((bits & 0x000fffffffffffffLL) | (int64_t{1022} << 52));
        // det_log2_parts.
        const I low = m[i] < 0.70710678118654752440;
        const D doubled = m[i] * 2.0;
        m[i] = low ? doubled : m[i];
        ex[i] = low ? ex[i] - 1 : ex[i];
    }
    for (int i = 0; i < N; ++i) s[i] = (m[i] - 1.0) / (m[i] + 1.0);
    for (int i = 0; i < N; ++i) s2[i] = s[i] * s[i];
    horner<W, N>(s2, kDetLogSeries, series);
    for (int i = 0; i < N; ++i) {
        const D log2e = to_double<W>(ex[i]) + s[i] * series[i] * kDetTwoOverLn2;
        // det_exp2_moderate of y * log2e: n = floor(x + 0.5), the series of 2^f, 2^n from bits.
        const D x = y * log2e;
        const D t = x + 0.5;
        const D nearest = (t + kMagic) - kMagic;
        const D below = nearest - 1.0;
        n[i] = nearest > t ? below : nearest;
        f[i] = (x - n[i]) * kDetLn2;
    }
    horner<W, N>(f, kDetExpSeries, series);
    for (int i = 0; i < N; ++i) {
        // n + 1023 is in [590, 1456]: added to 2^52 + 2^51 it is the low bits of the mantissa.
        const I biased = ((I)(n[i] + 1023.0 + kMagic)) & 0xfff;
        const D power = series[i] * (D)(biased << 52);
        // det_pow's cases: 0 for e = 0, 1 for e = 1.
        out[i] = e[i] > 0.0 ? (e[i] == 1.0 ? splat<W>(1.0) : power) : splat<W>(0.0);
    }
}

// Whether any lane of a comparison's mask is set.
template <int W>
[[gnu::always_inline]] inline bool any_lane(typename Lanes<W>::i mask) {
    int64_t r = 0;
    for (int k = 0; k < W; ++k) r |= mask[k];
    return r != 0;
}

// Terrain::shape for N vectors, interleaved as pow_units is.
template <int W, int N>
[[gnu::always_inline]] inline void shape_lanes(const ShapeConstants& c, const typename Lanes<W>::d (&detail)[N],
                                               const typename Lanes<W>::d (&biome)[N], typename Lanes<W>::d (&out)[N]) {
    using D = typename Lanes<W>::d;
    using I = typename Lanes<W>::i;
    D e[N], b[N], wm[N], mountains[N];
    I on_mountains[N], any = {};
    for (int i = 0; i < N; ++i) {
        e[i] = clamp01<W>(0.5 + c.detail_scale * detail[i]);
        b[i] = clamp01<W>(0.5 + c.biome_scale * biome[i]);
        wm[i] = smoothstep<W>(c.mountain_lo, c.mountain_hi, b[i]);
        on_mountains[i] = wm[i] > 0.0;
        any |= on_mountains[i];
        mountains[i] = splat<W>(0.0);
    }
    // The power (two thirds of the shape's arithmetic) only for vectors with mountain ground:
    // most of the world has none.
    if (any_lane<W>(any)) {
        D power[N];
        pow_units<W, N>(e, c.redistribution, power);
        for (int i = 0; i < N; ++i) mountains[i] = on_mountains[i] ? c.mountain_height_m * power[i] : mountains[i];
    }
    for (int i = 0; i < N; ++i) {
        const D hills = c.hill_height_m * e[i];
        const D land = c.land_base_m + (hills + wm[i] * (mountains[i] - hills));
        const D ws = smoothstep<W>(c.water_lo, c.water_hi, b[i]);
        const D seabed = -c.sea_depth_m * (0.4 + 0.6 * (1.0 - e[i]));
        out[i] = c.water_level_m + c.scale_y * (seabed + ws * (land - seabed));
    }
}

// Vectors a group (pow_units): 2 and 3 took 17% and 35% off a strip of mountain ground on the
// Zen 3 machine (AVX2), 4 and 6 some 45%, 8 less than 4 (its registers spill).
constexpr int kGroup = 4;

// N vectors of samples from detail, biome and out on. (A function, not a lambda: a lambda would
// be compiled for the baseline instruction set, not its caller's.)
template <int W, int N>
[[gnu::always_inline]] inline void shape_vectors(const ShapeConstants& c, const double* detail, const double* biome, float* out) {
    using D = typename Lanes<W>::d;
    using DU = typename Lanes<W>::du;
    using FU = typename Lanes<W>::fu;
    D d[N], b[N], h[N];
    for (int i = 0; i < N; ++i) d[i] = *reinterpret_cast<const DU*>(detail + i * W), b[i] = *reinterpret_cast<const DU*>(biome + i * W);
    shape_lanes<W, N>(c, d, b, h);
    for (int i = 0; i < N; ++i) *reinterpret_cast<FU*>(out + i * W) = __builtin_convertvector(h[i], typename Lanes<W>::f);
}

template <int W>
[[gnu::always_inline]] inline void strip(const ShapeConstants& c, size_t n, const double* detail, const double* biome, float* out) {
    using D = typename Lanes<W>::d;
    using F = typename Lanes<W>::f;
    size_t k = 0;
    for (; k + kGroup * W <= n; k += kGroup * W) shape_vectors<W, kGroup>(c, detail + k, biome + k, out + k);
    for (; k + W <= n; k += W) shape_vectors<W, 1>(c, detail + k, biome + k, out + k);
    if (k == n) return;
    // The last samples in a vector padded with zeros (any value would do: lanes do not mix).
    D d[1] = {}, b[1] = {}, h[1];
    for (size_t j = 0; k + j < n; ++j) d[0][j] = detail[k + j], b[0][j] = biome[k + j];
    shape_lanes<W, 1>(c, d, b, h);
    const F hf = __builtin_convertvector(h[0], F);
    for (size_t j = 0; k + j < n; ++j) out[k + j] = hf[j];
}

template <int W, int N>
[[gnu::always_inline]] inline void pow_vectors(const double* x, double y, double* out) {
    using D = typename Lanes<W>::d;
    using DU = typename Lanes<W>::du;
    D e[N], p[N];
    for (int i = 0; i < N; ++i) e[i] = *reinterpret_cast<const DU*>(x + i * W);
    pow_units<W, N>(e, y, p);
    for (int i = 0; i < N; ++i) *reinterpret_cast<DU*>(out + i * W) = p[i];
}

template <int W>
[[gnu::always_inline]] inline void pow_strip(size_t n, const double* x, double y, double* out) {
    using D = typename Lanes<W>::d;
    size_t k = 0;
    for (; k + kGroup * W <= n; k += kGroup * W) pow_vectors<W, kGroup>(x + k, y, out + k);
    for (; k + W <= n; k += W) pow_vectors<W, 1>(x + k, y, out + k);
    if (k == n) return;
    // The last samples in a vector padded with zeros, as strip's.
    D e[1] = {}, p[1];
    for (size_t j = 0; k + j < n; ++j) e[0][j] = x[k + j];
    pow_units<W, 1>(e, y, p);
    for (size_t j = 0; k + j < n; ++j) out[k + j] = p[0][j];
}

double one_sample(const ShapeConstants& c, double detail, double biome) {
    using D = typename Lanes<1>::d;
    const D d[1] = {D{detail}}, b[1] = {D{biome}};
    D h[1];
    shape_lanes<1, 1>(c, d, b, h);
    return h[0][0];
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

double shape_one(const ShapeConstants& c, double detail, double biome) { return one_sample(c, detail, biome); }

ShapeWeights shape_weights_one(const ShapeConstants& c, double biome) {
    using D = typename Lanes<1>::d;
    const D b = clamp01<1>(0.5 + c.biome_scale * D{biome});
    return {smoothstep<1>(c.water_lo, c.water_hi, b)[0], smoothstep<1>(c.mountain_lo, c.mountain_hi, b)[0]};
}

void shape_strip(const ShapeConstants& c, size_t n, const double* detail, const double* biome, float* out) {
    using Strip = void (*)(const ShapeConstants&, size_t, const double*, const double*, float*);
    kernel_for_level<Strip>(PATCHWORK_KERNELS(strip))(c, n, detail, biome, out);
}

void det_pow_strip(size_t n, const double* x, double y, double* out) {
    using Pow = void (*)(size_t, const double*, double, double*);
    kernel_for_level<Pow>(PATCHWORK_KERNELS(pow))(n, x, y, out);
}

} // namespace patchwork
