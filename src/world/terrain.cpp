#include "patchwork/terrain.hpp"
#include "world/terrain_scratch.hpp"

#include "core/det_math.hpp"
#include "world/shape_kernel.hpp"

#include <atomic>

namespace patchwork {

namespace {
// fBm values cluster around 0 (a sum of independent octaves); these stretch the usual range
// to about [-1, 1] before mapping to [0, 1], so the biome thresholds and the exponent act on a
// well-spread value. Chosen by looking at histograms of the default world.
constexpr double kDetailStretch = 1.5;
constexpr double kBiomeStretch = 1.7;
} // namespace

Terrain::Terrain(const WorldParams& params) : params_(params) {
    static std::atomic<uint64_t> next_id{1};
    instance_id_ = next_id.fetch_add(1, std::memory_order_relaxed);
    const double spacing = params.sample_spacing_m();
    const double wx = params.noise.wavelength_m * params.scale.x / spacing;
    const double wz = params.noise.wavelength_m * params.scale.z / spacing;
    detail_ = Fbm(static_cast<uint64_t>(params.seed), HashPurpose::DetailGradient,
                  static_cast<int>(params.noise.octaves), wx, wz, params.noise.lacunarity,
                  params.noise.gain);
    const double bx = params.biome.wavelength_m * params.scale.x / spacing;
    const double bz = params.biome.wavelength_m * params.scale.z / spacing;
    biome_ = Fbm(static_cast<uint64_t>(params.seed), HashPurpose::BiomeGradient,
                 static_cast<int>(params.biome.octaves), bx, bz, 2.0, 0.5);
    for (int level = 0; level <= kMaxLevel; ++level) {
        detail_octaves_[level] = detail_.octaves_for_step(int64_t{1} << level);
        biome_octaves_[level] = biome_.octaves_for_step(int64_t{1} << level);
    }
}

double Terrain::mesh_max_error_m(int level) const {
    const HeightRange r = height_range();
    double bound = params_.sampling.max_error * (r.max_m - r.min_m);
    for (int k = 0; k < level; ++k) bound *= params_.lod.error_growth;  // exact steps, no libm
    return bound;
}

// The one place where the two noise fields become a height (the scalar path; the batch path's
// shape_strip does the same operations on vectors and is tested against it bit for bit).
double Terrain::shape(double detail, double biome) const {
    const WorldParams::Terrain& t = params_.terrain;
    const WorldParams::Biome& bp = params_.biome;
    const double e = clamp01(0.5 + 0.5 * kDetailStretch * detail);
    const double b = clamp01(0.5 + 0.5 * kBiomeStretch * biome);

    const double hills = t.hill_height_m * e;
    const double wm = smoothstep(bp.mountain_threshold - bp.blend, bp.mountain_threshold + bp.blend, b);
    // Only mountain ground pays for the power.
    const double mountains = wm > 0.0 ? t.mountain_height_m * det_pow(e, params_.noise.redistribution) : 0.0;
    const double land = t.land_base_m + lerp(hills, mountains, wm);

    const double ws = smoothstep(bp.water_threshold - bp.blend, bp.water_threshold + bp.blend, b);
    const double seabed = -t.sea_depth_m * (0.4 + 0.6 * (1.0 - e));
    return params_.water.level_m + params_.scale.y * lerp(seabed, land, ws);
}

double Terrain::height_at(const SamplePos& p, int level) const {
    return shape(detail_.at(p, detail_octaves_[level]), biome_.at(p, biome_octaves_[level]));
}

Terrain::Cross Terrain::height_cross(const SamplePos& p) const {
    double detail[5], biome[5];
    detail_.at_cross(p, detail_octaves_[0], detail);
    biome_.at_cross(p, biome_octaves_[0], biome);
    return {shape(detail[0], biome[0]), shape(detail[1], biome[1]), shape(detail[2], biome[2]), shape(detail[3], biome[3]),
            shape(detail[4], biome[4])};
}

namespace {
// 16384: 63 rows of a 257-sample tile (the two fields' 256 KiB stay in a 512 KiB L2 cache).
// Each strip pays its own set-up (the octaves' corner gradients and first gathers), so taller
// strips cost less per sample until the fields outgrow the cache. On the first (AVX-512)
// development VM 4096 samples took 0.85 ms a tile, 8192 0.75 ms, 16384 0.77-0.82 ms
// (BM_StageHeights, alternating); on the second (Zen 3, AVX2), after the columns' coordinates
// were kept from strip to strip, 16384 took 2.6% fewer instructions than 8192 and 2.5-6% less
// time (fastest of 60, five alternating runs), a whole tile at once 4.6% fewer instructions
// but times that swung with the cache (0.80-1.41 against 0.86-1.15 ms).
constexpr int kStripSamples = 16384;
} // namespace

void Terrain::height_grid(int level, int64_t ix0, int64_t iz0, int nx, int nz, float* out,
                          TerrainScratch& s) const {
    const int64_t step = int64_t{1} << level;
    // In strips of rows, kStripSamples samples at most: a strip's two noise fields (2 x 64 KiB
    // of doubles) stay in the L2 cache and are reused, so a tile touches only its output as
    // fresh memory. A whole-tile pass needed 1 MiB of fresh scratch: most of a cold tile's time
    // on a VM where first touch of memory is slow. Every sample is computed by the same
    // arithmetic whatever the strip, so the heights are the same bits.
    const int strip = std::max(1, std::min(nz, kStripSamples / std::max(nx, 1)));
    // Terrain::shape's constants, computed as it computes them, for the vectorised strips.
    const WorldParams::Terrain& t = params_.terrain;
    const WorldParams::Biome& bp = params_.biome;
    ShapeConstants constants;
    constants.detail_scale = 0.5 * kDetailStretch;
    constants.biome_scale = 0.5 * kBiomeStretch;
    constants.hill_height_m = t.hill_height_m, constants.mountain_height_m = t.mountain_height_m;
    constants.land_base_m = t.land_base_m, constants.sea_depth_m = t.sea_depth_m;
    constants.mountain_lo = bp.mountain_threshold - bp.blend, constants.mountain_hi = bp.mountain_threshold + bp.blend;
    constants.water_lo = bp.water_threshold - bp.blend, constants.water_hi = bp.water_threshold + bp.blend;
    constants.redistribution = params_.noise.redistribution;
    constants.water_level_m = params_.water.level_m, constants.scale_y = params_.scale.y;
    s.detail.resize(static_cast<size_t>(nx) * static_cast<size_t>(strip));
    s.biome.resize(s.detail.size());
    for (int z = 0; z < nz; z += strip) {
        const int rows = std::min(strip, nz - z);
        const size_t count = static_cast<size_t>(nx) * static_cast<size_t>(rows);
        detail_.grid(ix0, iz0 + z * step, nx, rows, step, detail_octaves_[level], s.detail.data(), s.detail_fbm);
        biome_.grid(ix0, iz0 + z * step, nx, rows, step, biome_octaves_[level], s.biome.data(), s.biome_fbm);
        shape_strip(constants, count, s.detail.data(), s.biome.data(), out + static_cast<size_t>(z) * static_cast<size_t>(nx));
    }
}

HeightRange Terrain::height_range() const {
    const WorldParams::Terrain& t = params_.terrain;
    const double top = t.land_base_m + (t.hill_height_m > t.mountain_height_m ? t.hill_height_m : t.mountain_height_m);
    return {params_.water.level_m - params_.scale.y * t.sea_depth_m,
            params_.water.level_m + params_.scale.y * top};
}

} // namespace patchwork
