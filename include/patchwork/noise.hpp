// Gradient noise and fBm on the global sample lattice.
//
// Method: 2-D gradient noise (Perlin, "Improving Noise", SIGGRAPH 2002: quintic fade, gradients
// at integer lattice points) summed over octaves as fractional Brownian motion (Musgrave, in
// Ebert et al., "Texturing and Modeling: A Procedural Approach", 1994). Gradients are one of 16
// unit directions picked by counter-based hashing of (seed, purpose, octave, lattice cell).
//
// Precision far from the origin (DESIGN.md §2): a position is an integer sample index plus a
// fraction. Each octave's frequency is a 16.48 fixed-point number of lattice cells per sample,
// so the lattice coordinate index*frequency is an exact 128-bit integer product: the lattice
// cell is its integer part and only the offset inside the cell becomes floating point. Tile
// (2^31, -2^31) gets exactly the same precision as tile (0, 0).
//
// Two paths give the same bits (tested): Fbm::at evaluates one position; Fbm::grid evaluates a
// whole grid of samples, computing per-column and per-row lattice data once and each lattice
// gradient once, then combining them with the same arithmetic in the same order.
//
// Levels of detail (DESIGN.md §8): a coarser tile samples the same lattice every `step`
// samples. Octaves whose wavelength is shorter than two steps would only alias there, so a
// coarse grid sums the leading octaves only (octaves_for_step) — a band-limited h, the same
// partial sum in the same order at every sample, still normalised by the full amplitude sum.
#pragma once

#include "patchwork/hash.hpp"
#include "patchwork/tile_coord.hpp"

#include <cstdint>
#include <memory>
#include <vector>

namespace patchwork {

/// Fractional bits of the fixed-point lattice frequency.
inline constexpr int kLatticeFracBits = 48;

/// One octave: its fixed-point frequency along x and z (lattice cells per sample, times
/// 2^kLatticeFracBits), its amplitude and its gradient stream.
struct NoiseOctave {
    int64_t freq_x = 0;
    int64_t freq_z = 0;
    double amplitude = 1.0;
    uint64_t seed = 0;
};

/// The buffers Fbm::grid reuses from one call to the next (the columns' lattice data, kept while
/// the columns stay the same; the rows'; the lattice gradients). One per thread at a time,
/// owned by the caller; move-only. What it held never changes a value: Fbm::grid gives at()'s
/// bits whatever it was used for before.
class FbmScratch {
public:
    FbmScratch();
    ~FbmScratch();
    FbmScratch(FbmScratch&&) noexcept;
    FbmScratch& operator=(FbmScratch&&) noexcept;

    struct Buffers;  ///< world/terrain_scratch.hpp (internal)
    Buffers& buffers() { return *buffers_; }

private:
    std::unique_ptr<Buffers> buffers_;
};

/// fBm of gradient noise. The result is roughly in [-1, 1] (|value| <= 1 is not guaranteed).
class Fbm {
public:
    Fbm() = default;

    /// wavelength_x/z: wavelength of the first octave in samples (> 0). Each further octave
    /// divides the wavelength by `lacunarity` and multiplies the amplitude by `gain`. Octaves
    /// whose wavelength falls below 2 samples are dropped: they would only alias.
    Fbm(uint64_t world_seed, HashPurpose purpose, int octaves, double wavelength_x,
        double wavelength_z, double lacunarity, double gain);

    /// The fBm at one position (the scalar path), summing the first `octaves` octaves (all by
    /// default; more than there are means all).
    double at(const SamplePos& p, int octaves = 1 << 30) const;

    /// at() at p (out[0]) and one sample to either side of it: x - 1, x + 1 (out[1], out[2]),
    /// z - 1, z + 1 (out[3], out[4]). The same bits as five calls, for less than half the
    /// hashing: the five positions share their lattice corners.
    void at_cross(const SamplePos& p, int octaves, double out[5]) const;

    /// The fBm at the samples ix0 + a·step, iz0 + b·step for a in [0, nx), b in [0, nz), written
    /// row by row (z outer) to out[0 .. nx*nz), summing the first `octaves` octaves. Gives
    /// exactly the bits of at() at each sample. step >= 1.
    void grid(int64_t ix0, int64_t iz0, int nx, int nz, int64_t step, int octaves, double* out,
              FbmScratch& scratch) const;
    /// All octaves, every sample.
    void grid(int64_t ix0, int64_t iz0, int nx, int nz, double* out, FbmScratch& scratch) const {
        grid(ix0, iz0, nx, nz, 1, static_cast<int>(octaves_.size()), out, scratch);
    }

    /// The octaves kept on a grid with `step` samples between points: the first octave and
    /// every further one whose wavelength is at least two steps along both axes.
    int octaves_for_step(int64_t step) const;

    const std::vector<NoiseOctave>& octaves() const { return octaves_; }

private:
    std::vector<NoiseOctave> octaves_;
    double inv_norm_ = 1.0;  // 1 / sum of amplitudes
};

/// One octave of gradient noise in lattice cell (cx, cz) at offset (fx, fz) in [0, 1)^2.
/// Roughly in [-1, 1].
double gradient_noise(uint64_t seed, int64_t cx, int64_t cz, double fx, double fz);

} // namespace patchwork
