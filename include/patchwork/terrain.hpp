// The height function h(x, z): a pure function of world position and WorldParams (DESIGN.md §1).
// Tiles only sample it, which is why neighbouring tiles agree on every shared sample.
//
// The paper's recipe (after Amit Patel, "Making maps with noise functions", 2015):
//   e = detail fBm mapped to [0, 1]             (octaves summed)
//   b = biome-filter fBm mapped to [0, 1]       (same noise, much longer wavelength)
//   hills     = hill_height * e
//   mountains = mountain_height * e^redistribution   (pushes mid values towards the extremes)
//   land      = land_base + lerp(hills, mountains, smoothstep around mountain_threshold of b)
//   seabed    = -sea_depth * (0.4 + 0.6 (1 - e))
//   h         = water_level + scale.y * lerp(seabed, land, smoothstep around water_threshold of b)
// The power uses det_pow (no libm), so h is bit-identical on every machine.
//
// Levels of detail (DESIGN.md §8): level L samples every 2^L-th global sample and sums only
// the octaves that do not alias at that spacing (Fbm::octaves_for_step), so h_L is a
// band-limited h. Level 0 is h itself. h_L is the same function wherever it is asked: a tile
// of level L and the border profile another tile computes for level L agree to the bit.
#pragma once

#include "patchwork/noise.hpp"
#include "patchwork/tile_coord.hpp"
#include "patchwork/world_params.hpp"

#include <array>
#include <cstdint>
#include <memory>
#include <vector>

namespace patchwork {

/// Bounds of h over the whole world, in metres (every sample lies inside).
struct HeightRange {
    double min_m = 0.0;
    double max_m = 0.0;
};

/// The buffers Terrain::height_grid reuses from one call to the next (a strip of both noise
/// fields and their FbmScratch). One per thread at a time, owned by the caller; move-only. What
/// it held never changes a height.
class TerrainScratch {
public:
    TerrainScratch();
    ~TerrainScratch();
    TerrainScratch(TerrainScratch&&) noexcept;
    TerrainScratch& operator=(TerrainScratch&&) noexcept;

    struct Buffers;  ///< world/terrain_scratch.hpp (internal)
    Buffers& buffers() { return *buffers_; }

private:
    std::unique_ptr<Buffers> buffers_;
};

/// The constants of the height shaping, derived once from the world parameters by the Terrain:
/// what turns the two noise fields into a height, at one sample or over a strip of them. Plain
/// data; the arithmetic that reads it is compiled into the library only.
struct ShapeConstants {
    double detail_scale = 0.0, biome_scale = 0.0;  ///< 0.5 × each field's stretch
    double hill_height_m = 0.0, mountain_height_m = 0.0, land_base_m = 0.0, sea_depth_m = 0.0;
    double mountain_lo = 0.0, mountain_hi = 0.0;    ///< the mountain weight's smoothstep edges (biome value)
    double water_lo = 0.0, water_hi = 0.0;          ///< the land weight's smoothstep edges (biome value)
    double redistribution = 1.0;                    ///< the mountains' exponent, [0.25, 8]
    double water_level_m = 0.0, scale_y = 1.0;
};

class Terrain {
public:
    /// Precomputes the octave lattices (microseconds). params must be valid.
    explicit Terrain(const WorldParams& params);

    /// h_level at one position, in metres (the scalar path). level in [0, kMaxLevel].
    double height_at(const SamplePos& p, int level = 0) const;

    /// h (level 0, metres) at p and one sample to either side along x and along z, for central
    /// differences: the same bits as height_at at each of the five positions, in about half
    /// its time (Fbm::at_cross).
    struct Cross {
        double centre, x_minus, x_plus, z_minus, z_plus;
    };
    Cross height_cross(const SamplePos& p) const;

    /// The sample position of the world point (x_m, z_m) metres: floor(x_m / spacing) samples
    /// plus the fraction, spacing = WorldParams::sample_spacing_m(). As precise as the doubles
    /// given (1e-4 m at 5.5e11 m from the origin; for more, build a SamplePos from integers).
    SamplePos sample_at_m(double x_m, double z_m) const;

    /// h (level 0) at the world point (x_m, z_m), in metres: the ground, which lies below
    /// water.level_m under the sea and lakes (the water surface is max of the two). The bits of
    /// height_at(sample_at_m(x_m, z_m)). Thread-safe; about a microsecond.
    double height_at_m(double x_m, double z_m) const;

    /// How the height function blends its three biomes at a point: the weights it used there,
    /// each in [0, 1], summing to 1 up to rounding.
    struct BiomeWeights {
        double water = 0.0;      ///< sea and lakes: the seabed's share
        double hills = 0.0;      ///< rolling hills: the lowland's share
        double mountains = 0.0;  ///< mountains
    };
    /// The biome weights at the world point (x_m, z_m) metres. Thread-safe.
    BiomeWeights biome_at_m(double x_m, double z_m) const;

    /// h at a global sample index, in metres.
    double height_at_sample(int64_t ix, int64_t iz, int level = 0) const {
        return height_at(SamplePos{ix, iz, 0.0, 0.0}, level);
    }

    /// h_level over the global samples (ix0 + a·2^level, iz0 + b·2^level), a in [0, nx),
    /// b in [0, nz), row by row (z outer), rounded to float. Bit-identical to
    /// float(height_at_sample(ix, iz, level)) at every sample (the batch path).
    void height_grid(int level, int64_t ix0, int64_t iz0, int nx, int nz, float* out, TerrainScratch& scratch) const;
    /// Level 0: h over the samples [ix0, ix0+nx) × [iz0, iz0+nz).
    void height_grid(int64_t ix0, int64_t iz0, int nx, int nz, float* out, TerrainScratch& scratch) const {
        height_grid(0, ix0, iz0, nx, nz, out, scratch);
    }

    /// Bounds of h over the world: used to normalise height colouring and error fractions.
    HeightRange height_range() const;

    /// The adaptive mesher's error bound in metres at `level`: sampling.max_error × the height
    /// range × lod.error_growth^level.
    double mesh_max_error_m(int level = 0) const;

    const WorldParams& params() const { return params_; }

    /// A number no other terrain of this process has (a copy keeps it: its contents are the
    /// same). Caches of values derived from a terrain key on it, so an entry of another world,
    /// or of a terrain since destroyed whose address a new one reuses, can never match.
    uint64_t instance_id() const { return instance_id_; }

private:
    WorldParams params_;
    ShapeConstants shape_;
    Fbm detail_;
    Fbm biome_;
    std::array<int, kMaxLevel + 1> detail_octaves_{};  // octaves summed at each level
    std::array<int, kMaxLevel + 1> biome_octaves_{};
    uint64_t instance_id_ = 0;
};

} // namespace patchwork
