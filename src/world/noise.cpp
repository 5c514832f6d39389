// Gradient noise and fBm; see noise.hpp for the method and the precision scheme.
#include "patchwork/noise.hpp"
#include "core/simd_level.hpp"
#include "world/terrain_scratch.hpp"

#include <algorithm>
#include <cassert>
#include <cmath>
#include <utility>

namespace patchwork {

namespace {

// 16 unit gradient directions, k * 22.5 degrees, as exact literals (no sin/cos at run time).
constexpr double kC = 0.92387953251128674;  // cos 22.5°
constexpr double kS = 0.38268343236508978;  // sin 22.5°
constexpr double kR = 0.70710678118654752;  // cos 45°
constexpr double kGradX[16] = {1, kC, kR, kS, 0, -kS, -kR, -kC, -1, -kC, -kR, -kS, 0, kS, kR, kC};
constexpr double kGradZ[16] = {0, kS, kR, kC, 1, kC, kR, kS, 0, -kS, -kR, -kC, -1, -kC, -kR, -kS};

// The largest value 2-D gradient noise with unit gradients reaches is sqrt(2)/2; scale to ~[-1,1].
constexpr double kNoiseScale = 1.41421356237309505;

constexpr int64_t kFracMask = (int64_t{1} << kLatticeFracBits) - 1;
constexpr double kFracUnit = 1.0 / static_cast<double>(int64_t{1} << kLatticeFracBits);

inline int gradient_index(uint64_t seed, int64_t cx, int64_t cz) {
    return static_cast<int>(hash_coords(seed, HashPurpose::DetailGradient, cx, cz) >> 60);
}

// Perlin's quintic fade 6t^5 - 15t^4 + 10t^3.
inline double fade(double t) { return t * t * t * (t * (t * 6.0 - 15.0) + 10.0); }

// Splits the lattice coordinate (index + frac) * freq into cell and offset, exactly.
inline void lattice_coord(int64_t index, double frac, int64_t freq, int64_t& cell, double& offset) {
    __int128 p = static_cast<__int128>(index) * freq;
    if (frac != 0.0) p += static_cast<int64_t>(frac * static_cast<double>(freq));
    cell = static_cast<int64_t>(p >> kLatticeFracBits);  // arithmetic shift: floor
    offset = static_cast<double>(static_cast<int64_t>(p & kFracMask)) * kFracUnit;
}

// The one place where corner gradients become a noise value: both paths call it, so they
// agree to the bit. The x terms of the four dot products (g·x, with x the offset from each
// corner) come in already multiplied: the batch path computes them once per lattice row and
// column, for every sample row of the cell (the products are the same roundings either way).
inline double combine_products(double p00, double g00z, double p10, double g10z, double p01, double g01z, double p11,
                               double g11z, double fz, double u, double v) {
    const double fz1 = fz - 1.0;
    const double d00 = p00 + g00z * fz;
    const double d10 = p10 + g10z * fz;
    const double d01 = p01 + g01z * fz1;
    const double d11 = p11 + g11z * fz1;
    const double a = d00 + u * (d10 - d00);
    const double b = d01 + u * (d11 - d01);
    return (a + v * (b - a)) * kNoiseScale;
}

inline double combine(double g00x, double g00z, double g10x, double g10z, double g01x,
                      double g01z, double g11x, double g11z, double fx, double fz, double u,
                      double v) {
    const double fx1 = fx - 1.0;
    return combine_products(g00x * fx, g00z, g10x * fx1, g10z, g01x * fx, g01z, g11x * fx1, g11z, fz, u, v);
}

// Up to kRowsAtOnce sample rows of one octave: dst[k] += amp * combine(...) over each row, from
// each column's cell's corners on the cell's lower lattice row in `lower` and on its upper one
// in `upper` (four arrays of nx each: the left corner's gradient x times the sample's x offset,
// its gradient z, the same for the right corner). Rows in the same lattice row share those
// corners: loaded once for all of them, the loop is no longer bound by its loads. Row r has its
// z offset fz[r] and fade v[r], and its sums at dst + r * nx. Contiguous arrays and no branches:
// loops the compiler vectorises. The first octave starts each sum from 0.0 instead of reading
// dst and the last multiplies by the normalisation as it stores: the same operations as a
// zeroed grid and a final pass, without two more passes over the strip.
// Four rows at once: 0.64 -> 0.51 ms a tile's heights (BM_StageHeights; two rows 0.59, eight
// 0.70: their sums no longer fit the registers).
constexpr int kRowsAtOnce = 4;
using RowKernel = void (*)(int nx, const double* lower, const double* upper, const double* ux, const double* fz, const double* v,
                           int rows, double amp, bool first, bool last, double norm, double* dst);

template <int Rows, bool First, bool Last>
[[gnu::always_inline]] inline void row_loop(size_t n, const double* __restrict lower, const double* __restrict upper,
                                             const double* __restrict ux, const double* fz, const double* v, double amp,
                                             double norm, double* __restrict dst) {
    const double* __restrict p00 = lower;
    const double* __restrict c00z = lower + n;
    const double* __restrict p10 = lower + 2 * n;
    const double* __restrict c10z = lower + 3 * n;
    const double* __restrict p01 = upper;
    const double* __restrict c01z = upper + n;
    const double* __restrict p11 = upper + 2 * n;
    const double* __restrict c11z = upper + 3 * n;
    double fzr[Rows], vr[Rows];
    for (int r = 0; r < Rows; ++r) fzr[r] = fz[r], vr[r] = v[r];
    for (size_t k = 0; k < n; ++k) {
        for (int r = 0; r < Rows; ++r) {
            double* __restrict d = dst + static_cast<size_t>(r) * n;
            const double sum = (First ? 0.0 : d[k]) + amp * combine_products(p00[k], c00z[k], p10[k], c10z[k], p01[k], c01z[k], p11[k],
                                                                           c11z[k], fzr[r], ux[k], vr[r]);
            d[k] = Last ? sum * norm : sum;
        }
    }
}

template <int Rows>
[[gnu::always_inline]] inline void rows_body(size_t n, const double* lower, const double* upper, const double* ux, const double* fz,
                                              const double* v, double amp, bool first, bool last, double norm, double* dst) {
    if (first && last) row_loop<Rows, true, true>(n, lower, upper, ux, fz, v, amp, norm, dst);
    else if (first) row_loop<Rows, true, false>(n, lower, upper, ux, fz, v, amp, norm, dst);
    else if (last) row_loop<Rows, false, true>(n, lower, upper, ux, fz, v, amp, norm, dst);
    else row_loop<Rows, false, false>(n, lower, upper, ux, fz, v, amp, norm, dst);
}

[[gnu::always_inline]] inline void row_body(int nx, const double* lower, const double* upper, const double* ux, const double* fz,
                                             const double* v, int rows, double amp, bool first, bool last, double norm, double* dst) {
    const size_t n = static_cast<size_t>(nx);
    switch (rows) {
    case 4: return rows_body<4>(n, lower, upper, ux, fz, v, amp, first, last, norm, dst);
    case 3: return rows_body<3>(n, lower, upper, ux, fz, v, amp, first, last, norm, dst);
    case 2: return rows_body<2>(n, lower, upper, ux, fz, v, amp, first, last, norm, dst);
    default: return rows_body<1>(n, lower, upper, ux, fz, v, amp, first, last, norm, dst);
    }
}

void row_baseline(int nx, const double* lower, const double* upper, const double* ux, const double* fz, const double* v, int rows,
                  double amp, bool first, bool last, double norm, double* dst) {
    row_body(nx, lower, upper, ux, fz, v, rows, amp, first, last, norm, dst);
}
#if defined(PATCHWORK_SIMD_X86)
PATCHWORK_TARGET_AVX2 void row_avx2(int nx, const double* lower, const double* upper, const double* ux, const double* fz,
                                    const double* v, int rows, double amp, bool first, bool last, double norm, double* dst) {
    row_body(nx, lower, upper, ux, fz, v, rows, amp, first, last, norm, dst);
}
PATCHWORK_TARGET_AVX512 void row_avx512(int nx, const double* lower, const double* upper, const double* ux, const double* fz,
                                        const double* v, int rows, double amp, bool first, bool last, double norm, double* dst) {
    row_body(nx, lower, upper, ux, fz, v, rows, amp, first, last, norm, dst);
}
#endif

RowKernel row_kernel() { return kernel_for_level<RowKernel>(PATCHWORK_KERNELS(row)); }

} // namespace

double gradient_noise(uint64_t seed, int64_t cx, int64_t cz, double fx, double fz) {
    const int i00 = gradient_index(seed, cx, cz);
    const int i10 = gradient_index(seed, cx + 1, cz);
    const int i01 = gradient_index(seed, cx, cz + 1);
    const int i11 = gradient_index(seed, cx + 1, cz + 1);
    return combine(kGradX[i00], kGradZ[i00], kGradX[i10], kGradZ[i10], kGradX[i01], kGradZ[i01],
                   kGradX[i11], kGradZ[i11], fx, fz, fade(fx), fade(fz));
}

Fbm::Fbm(uint64_t world_seed, HashPurpose purpose, int octaves, double wavelength_x,
         double wavelength_z, double lacunarity, double gain) {
    assert(octaves >= 1 && wavelength_x > 0.0 && wavelength_z > 0.0 && "Fbm: bad octave set-up");
    double wx = wavelength_x, wz = wavelength_z, amp = 1.0, norm = 0.0;
    for (int o = 0; o < octaves; ++o) {
        if (o > 0 && (wx < 2.0 || wz < 2.0)) break;
        NoiseOctave oct;
        // Rounding the frequency to 48 fractional bits is exact and the same everywhere.
        oct.freq_x = std::llround(static_cast<double>(int64_t{1} << kLatticeFracBits) / wx);
        oct.freq_z = std::llround(static_cast<double>(int64_t{1} << kLatticeFracBits) / wz);
        oct.amplitude = amp;
        oct.seed = hash_coords(world_seed, purpose, o);
        octaves_.push_back(oct);
        norm += amp;
        wx /= lacunarity;
        wz /= lacunarity;
        amp *= gain;
    }
    inv_norm_ = 1.0 / norm;
}

void Fbm::at_cross(const SamplePos& p, int octaves, double out[5]) const {
    // Each point's (x, z) index into the three lattice coordinates computed per axis.
    constexpr int kAt[5][2] = {{1, 1}, {0, 1}, {2, 1}, {1, 0}, {1, 2}};
    double sum[5] = {0.0, 0.0, 0.0, 0.0, 0.0};
    const size_t count = std::min(static_cast<size_t>(std::max(octaves, 0)), octaves_.size());
    for (size_t k = 0; k < count; ++k) {
        const NoiseOctave& o = octaves_[k];
        int64_t cx[3], cz[3];
        double fx[3], fz[3], ux[3], uz[3];
        for (int a = 0; a < 3; ++a) {
            lattice_coord(p.ix - 1 + a, p.fx, o.freq_x, cx[a], fx[a]);
            lattice_coord(p.iz - 1 + a, p.fz, o.freq_z, cz[a], fz[a]);
            ux[a] = fade(fx[a]), uz[a] = fade(fz[a]);
        }
        // Two samples span at most one cell wherever the wavelength is two samples or more
        // (every octave but perhaps the first): the corners fit a 3 × 3 window.
        const int64_t wx = cx[2] - cx[0] + 2, wz = cz[2] - cz[0] + 2;
        if (wx > 3 || wz > 3) {
            for (int q = 0; q < 5; ++q)
                sum[q] += o.amplitude * gradient_noise(o.seed, cx[kAt[q][0]], cz[kAt[q][1]], fx[kAt[q][0]], fz[kAt[q][1]]);
            continue;
        }
        int g[3][3];
        for (int b = 0; b < wz; ++b)
            for (int a = 0; a < wx; ++a) g[b][a] = gradient_index(o.seed, cx[0] + a, cz[0] + b);
        for (int q = 0; q < 5; ++q) {
            const int a = kAt[q][0], b = kAt[q][1];
            const int i = static_cast<int>(cx[a] - cx[0]), j = static_cast<int>(cz[b] - cz[0]);
            const int i00 = g[j][i], i10 = g[j][i + 1], i01 = g[j + 1][i], i11 = g[j + 1][i + 1];
            // gradient_noise's combine() of the same corners and offsets.
            sum[q] += o.amplitude * combine(kGradX[i00], kGradZ[i00], kGradX[i10], kGradZ[i10], kGradX[i01], kGradZ[i01],
                                            kGradX[i11], kGradZ[i11], fx[a], fz[b], ux[a], uz[b]);
        }
    }
    for (int q = 0; q < 5; ++q) out[q] = sum[q] * inv_norm_;
}

int Fbm::octaves_for_step(int64_t step) const {
    // Wavelength >= 2 steps  <=>  freq * 2 * step <= 2^48 (one lattice cell per two steps).
    int n = 1;
    while (n < static_cast<int>(octaves_.size())) {
        const NoiseOctave& o = octaves_[static_cast<size_t>(n)];
        const __int128 lim = static_cast<__int128>(1) << kLatticeFracBits;
        if (static_cast<__int128>(o.freq_x) * 2 * step > lim || static_cast<__int128>(o.freq_z) * 2 * step > lim) break;
        ++n;
    }
    return n;
}

double Fbm::at(const SamplePos& p, int octaves) const {
    double sum = 0.0;
    const size_t count = std::min(static_cast<size_t>(std::max(octaves, 0)), octaves_.size());
    for (size_t k = 0; k < count; ++k) {
        const NoiseOctave& o = octaves_[k];
        int64_t cx, cz;
        double fx, fz;
        lattice_coord(p.ix, p.fx, o.freq_x, cx, fx);
        lattice_coord(p.iz, p.fz, o.freq_z, cz, fz);
        sum += o.amplitude * gradient_noise(o.seed, cx, cz, fx, fz);
    }
    return sum * inv_norm_;
}

FbmScratch::FbmScratch() : buffers_(std::make_unique<Buffers>()) {}
FbmScratch::~FbmScratch() = default;
FbmScratch::FbmScratch(FbmScratch&&) noexcept = default;
FbmScratch& FbmScratch::operator=(FbmScratch&&) noexcept = default;

void Fbm::grid(int64_t ix0, int64_t iz0, int nx, int nz, int64_t step, int octaves, double* out,
               FbmScratch& scratch) const {
    FbmScratch::Buffers& s = scratch.buffers();
    assert(step >= 1 && "Fbm::grid: step must be at least one sample");
    const size_t count = static_cast<size_t>(nx) * static_cast<size_t>(nz);
    s.cell_z.resize(nz), s.frac_z.resize(nz), s.fade_z.resize(nz);

    const RowKernel row = row_kernel();
    const size_t used = std::min(static_cast<size_t>(std::max(octaves, 0)), octaves_.size());
    if (used == 0) {
        for (size_t k = 0; k < count; ++k) out[k] = 0.0 * inv_norm_;
        return;
    }
    // The columns' lattice coordinates, unless the scratch holds them for these columns and
    // these octaves' frequencies: everything they are computed from.
    bool kept = s.columns_ix0 == ix0 && s.columns_step == step && s.columns_nx == nx && s.columns_freq.size() == used;
    for (size_t oi = 0; kept && oi < used; ++oi) kept = s.columns_freq[oi] == octaves_[oi].freq_x;
    if (!kept) {
        s.cell_x.resize(used * nx), s.frac_x.resize(used * nx), s.fade_x.resize(used * nx);
        s.columns_freq.resize(used);
        for (size_t oi = 0; oi < used; ++oi) {
            s.columns_freq[oi] = octaves_[oi].freq_x;
            for (int j = 0; j < nx; ++j) {
                const size_t k = oi * nx + j;
                lattice_coord(ix0 + j * step, 0.0, octaves_[oi].freq_x, s.cell_x[k], s.frac_x[k]);
                s.fade_x[k] = fade(s.frac_x[k]);
            }
        }
        s.columns_ix0 = ix0, s.columns_step = step, s.columns_nx = nx;
    }
    // The sum starts from 0.0 in the first octave and is multiplied by inv_norm_ in the last
    // (see row_loop): a sample's operations are Fbm::at's, in its order.
    for (size_t oi = 0; oi < used; ++oi) {
        const NoiseOctave& o = octaves_[oi];
        const bool first = oi == 0, last = oi + 1 == used;
        const int64_t* cell_x = s.cell_x.data() + oi * nx;
        const double* frac_x = s.frac_x.data() + oi * nx;
        const double* fade_x = s.fade_x.data() + oi * nx;
        for (int i = 0; i < nz; ++i) {
            lattice_coord(iz0 + i * step, 0.0, o.freq_z, s.cell_z[i], s.frac_z[i]);
            s.fade_z[i] = fade(s.frac_z[i]);
        }
        // Frequencies are positive, so cells grow with the index: the lattice points the grid
        // touches are the rectangle [cell_x[0], cell_x[nx-1]+1] × [cell_z[0], cell_z[nz-1]+1].
        const int64_t cx0 = cell_x[0], cz0 = s.cell_z[0];
        const int64_t gw64 = cell_x[nx - 1] - cx0 + 2, gh64 = s.cell_z[nz - 1] - cz0 + 2;
        const double amp = o.amplitude;
        if (gw64 * gh64 > 4 * static_cast<int64_t>(count)) {
            // A sparse grid (a coarse level's first octave: more cells than samples): hash
            // each sample's four corners instead of the whole rectangle. Same arithmetic.
            for (int i = 0; i < nz; ++i) {
                const int64_t cz = s.cell_z[i];
                double* dst = out + static_cast<size_t>(i) * nx;
                for (int j = 0; j < nx; ++j) {
                    const int64_t cx = cell_x[j];
                    const int i00 = gradient_index(o.seed, cx, cz), i10 = gradient_index(o.seed, cx + 1, cz);
                    const int i01 = gradient_index(o.seed, cx, cz + 1), i11 = gradient_index(o.seed, cx + 1, cz + 1);
                    const double sum = (first ? 0.0 : dst[j]) + amp * combine(kGradX[i00], kGradZ[i00], kGradX[i10], kGradZ[i10], kGradX[i01],
                                                                               kGradZ[i01], kGradX[i11], kGradZ[i11], frac_x[j],
                                                                               s.frac_z[i], fade_x[j], s.fade_z[i]);
                    dst[j] = last ? sum * inv_norm_ : sum;
                }
            }
            continue;
        }
        const int gw = static_cast<int>(gw64), gh = static_cast<int>(gh64);
        s.grad_x.resize(static_cast<size_t>(gw) * gh);
        s.grad_z.resize(static_cast<size_t>(gw) * gh);
        for (int b = 0; b < gh; ++b)
            for (int a = 0; a < gw; ++a) {
                const int g = gradient_index(o.seed, cx0 + a, cz0 + b);
                s.grad_x[static_cast<size_t>(b) * gw + a] = kGradX[g];
                s.grad_z[static_cast<size_t>(b) * gw + a] = kGradZ[g];
            }

        // The sample rows of one lattice row share its cells: gather each column's corner
        // gradients on the cell's two lattice rows once (with their x terms, combine_products),
        // then every sample row is one vectorised loop over contiguous arrays (row_kernel).
        // Moving up one lattice row, the upper row's become the lower's: only the new upper row
        // is gathered. Each sample is the same operations on the same values as Fbm::at's, so
        // the bits are the scalar path's.
        const size_t n = static_cast<size_t>(nx);
        s.corners.resize(8 * n);
        double* lower = s.corners.data();
        double* upper = lower + 4 * n;
        const auto gather = [&](int64_t lattice_row, double* dst) {
            const size_t r = static_cast<size_t>(lattice_row - cz0) * static_cast<size_t>(gw);
            for (size_t k = 0; k < n; ++k) {
                const size_t a = r + static_cast<size_t>(cell_x[k] - cx0);
                const double fx = frac_x[k];
                dst[k] = s.grad_x[a] * fx, dst[n + k] = s.grad_z[a];
                dst[2 * n + k] = s.grad_x[a + 1] * (fx - 1.0), dst[3 * n + k] = s.grad_z[a + 1];
            }
        };
        for (int i = 0; i < nz;) {
            const int64_t cell = s.cell_z[i];
            if (i == 0 || cell != s.cell_z[i - 1]) {
                if (i > 0 && cell == s.cell_z[i - 1] + 1) std::swap(lower, upper);
                else gather(cell, lower);
                gather(cell + 1, upper);
            }
            int rows = 1;
            while (rows < kRowsAtOnce && i + rows < nz && s.cell_z[i + rows] == cell) ++rows;
            row(nx, lower, upper, fade_x, s.frac_z.data() + i, s.fade_z.data() + i, rows, amp, first, last, inv_norm_,
                out + static_cast<size_t>(i) * n);
            i += rows;
        }
    }
}

} // namespace patchwork
