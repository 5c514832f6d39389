#include "patchwork/terrain.hpp"
#include "world/terrain_scratch.hpp"

#include "world/shape_kernel.hpp"

#include <atomic>
#include <cmath>

namespace patchwork {

namespace {

// fBm values cluster around 0 (a sum of independent octaves); these stretch the usual range
// to about [-1, 1] before mapping to [0, 1], so the biome thresholds and the exponent act on a
// well-spread value. Chosen by looking at histograms of the default world.
constexpr double kDetailStretch = 1.5;
constexpr double kBiomeStretch = 1.7;

// The one place where the world's parameters become the shaping's constants (shape_kernel.hpp
// is the one place where the constants and the two noise fields become a height).
ShapeConstants shape_constants(const WorldParams& p) {
    ShapeConstants c;
    c.detail_scale = 0.5 * kDetailStretch;
    c.biome_scale = 0.5 * kBiomeStretch;
    c.hill_height_m = p.terrain.hill_height_m, c.mountain_height_m = p.terrain.mountain_height_m;
    c.land_base_m = p.terrain.land_base_m, c.sea_depth_m = p.terrain.sea_depth_m;
    c.mountain_lo = p.biome.mountain_threshold - p.biome.blend, c.mountain_hi = p.biome.mountain_threshold + p.biome.blend;
    c.water_lo = p.biome.water_threshold - p.biome.blend, c.water_hi = p.biome.water_threshold + p.biome.blend;
    c.redistribution = p.noise.redistribution;
    c.water_level_m = p.water.level_m, c.scale_y = p.scale.y;
    return c;
}

} // namespace

Terrain::Terrain(const WorldParams& params) : params_(params), shape_(shape_constants(params)) {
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

double Terrain::height_at(const SamplePos& p, int level) const {
    return shape_one(shape_, detail_.at(p, detail_octaves_[level]), biome_.at(p, biome_octaves_[level]));
}

SamplePos Terrain::sample_at_m(double x_m, double z_m) const {
    const double s = params_.sample_spacing_m(), xs = x_m / s, zs = z_m / s;
    const double fx = std::floor(xs), fz = std::floor(zs);
    return {static_cast<int64_t>(fx), static_cast<int64_t>(fz), xs - fx, zs - fz};
}

double Terrain::height_at_m(double x_m, double z_m) const { return height_at(sample_at_m(x_m, z_m)); }

Terrain::BiomeWeights Terrain::biome_at_m(double x_m, double z_m) const {
    const ShapeWeights w = shape_weights_one(shape_, biome_.at(sample_at_m(x_m, z_m), biome_octaves_[0]));
    return {1.0 - w.land, w.land * (1.0 - w.mountains), w.land * w.mountains};
}

Terrain::Cross Terrain::height_cross(const SamplePos& p) const {
    double detail[5], biome[5];
    detail_.at_cross(p, detail_octaves_[0], detail);
    biome_.at_cross(p, biome_octaves_[0], biome);
    return {shape_one(shape_, detail[0], biome[0]), shape_one(shape_, detail[1], biome[1]), shape_one(shape_, detail[2], biome[2]),
            shape_one(shape_, detail[3], biome[3]), shape_one(shape_, detail[4], biome[4])};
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

TerrainScratch::TerrainScratch() : buffers_(std::make_unique<Buffers>()) {}
TerrainScratch::~TerrainScratch() = default;
TerrainScratch::TerrainScratch(TerrainScratch&&) noexcept = default;
TerrainScratch& TerrainScratch::operator=(TerrainScratch&&) noexcept = default;

void Terrain::height_grid(int level, int64_t ix0, int64_t iz0, int nx, int nz, float* out,
                          TerrainScratch& scratch) const {
    TerrainScratch::Buffers& s = scratch.buffers();
    const int64_t step = int64_t{1} << level;
    // In strips of rows, kStripSamples samples at most: a strip's two noise fields (2 x 64 KiB
    // of doubles) stay in the L2 cache and are reused, so a tile touches only its output as
    // fresh memory. A whole-tile pass needed 1 MiB of fresh scratch: most of a cold tile's time
    // on a VM where first touch of memory is slow. Every sample is computed by the same
    // arithmetic whatever the strip, so the heights are the same bits.
    const int strip = std::max(1, std::min(nz, kStripSamples / std::max(nx, 1)));
    s.detail.resize(static_cast<size_t>(nx) * static_cast<size_t>(strip));
    s.biome.resize(s.detail.size());
    for (int z = 0; z < nz; z += strip) {
        const int rows = std::min(strip, nz - z);
        const size_t count = static_cast<size_t>(nx) * static_cast<size_t>(rows);
        detail_.grid(ix0, iz0 + z * step, nx, rows, step, detail_octaves_[level], s.detail.data(), s.detail_fbm);
        biome_.grid(ix0, iz0 + z * step, nx, rows, step, biome_octaves_[level], s.biome.data(), s.biome_fbm);
        shape_strip(shape_, count, s.detail.data(), s.biome.data(), out + static_cast<size_t>(z) * static_cast<size_t>(nx));
    }
}

HeightRange Terrain::height_range() const {
    const WorldParams::Terrain& t = params_.terrain;
    const double top = t.land_base_m + (t.hill_height_m > t.mountain_height_m ? t.hill_height_m : t.mountain_height_m);
    return {params_.water.level_m - params_.scale.y * t.sea_depth_m,
            params_.water.level_m + params_.scale.y * top};
}

} // namespace patchwork
