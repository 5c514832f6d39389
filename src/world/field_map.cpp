#include "world/field_map.hpp"

#include "core/det_math.hpp"
#include "patchwork/hash.hpp"

#include <cmath>

namespace patchwork {

namespace {

struct CropShare {
    Crop crop;
    double cumulative;  // of the weights, in order
};
// Pasture is the most common, as in the paper's Irish countryside.
constexpr CropShare kCropShares[] = {
    {Crop::Pasture, 0.38}, {Crop::Meadow, 0.52}, {Crop::Wheat, 0.66}, {Crop::Barley, 0.77},
    {Crop::Rapeseed, 0.85}, {Crop::Fallow, 0.93}, {Crop::Ploughed, 1.0},
};

// A palette that reads as the paper's patchwork: greens of grazing, golds of grain, the
// yellow of rapeseed, browns of bare earth.
constexpr glm::vec3 kCropColor[] = {
    {0.42f, 0.68f, 0.26f},  // pasture
    {0.55f, 0.72f, 0.30f},  // meadow
    {0.86f, 0.74f, 0.36f},  // wheat
    {0.78f, 0.70f, 0.44f},  // barley
    {0.93f, 0.86f, 0.22f},  // rapeseed
    {0.62f, 0.60f, 0.36f},  // fallow
    {0.55f, 0.40f, 0.26f},  // ploughed
};

} // namespace

const char* crop_name(Crop crop) {
    static const char* const kNames[] = {"pasture", "meadow", "wheat", "barley", "rapeseed", "fallow", "ploughed"};
    return crop < Crop::Count ? kNames[static_cast<int>(crop)] : "?";
}

FieldMap::FieldMap(const Terrain& terrain) : terrain_(terrain) {
    const WorldParams& p = terrain.params();
    const double cells = std::floor(p.fields.cell_size_m / p.sample_spacing_m() + 0.5);
    cell_ = cells < 2.0 ? 2 : static_cast<int64_t>(cells);
    jitter_ = p.fields.jitter;
    seed_lo_ = (0.5 - 0.5 * jitter_) * static_cast<double>(cell_) - 1e-6;
    seed_hi_ = (0.5 + 0.5 * jitter_) * static_cast<double>(cell_) + 1e-6;
}

SamplePos FieldMap::seed(FieldId f) const {
    const uint64_t h = hash_coords(static_cast<uint64_t>(terrain_.params().seed), HashPurpose::FieldSeed, f.cx, f.cz);
    const double u = hash_to_unit(h), v = hash_to_unit(mix64(h));
    const double ox = (0.5 + jitter_ * (u - 0.5)) * static_cast<double>(cell_);
    const double oz = (0.5 + jitter_ * (v - 0.5)) * static_cast<double>(cell_);
    const double fx = std::floor(ox), fz = std::floor(oz);
    return {f.cx * cell_ + static_cast<int64_t>(fx), f.cz * cell_ + static_cast<int64_t>(fz), ox - fx, oz - fz};
}

FieldId FieldMap::field_at(const SamplePos& p) const {
    return nearest(p, [&](FieldId f) { return seed(f); });
}

bool FieldMap::farmable(double height_m, double gradient2) const {
    const WorldParams& p = terrain_.params();
    const double above = height_m - p.water.level_m;
    const double g = p.fields.max_gradient;
    return above >= p.fields.shore_m * p.scale.y && above <= p.fields.max_height_m * p.scale.y && gradient2 <= g * g;
}

bool FieldMap::is_farmland(FieldId f) const {
    const SamplePos s = seed(f);
    // Central differences over one sample each way.
    const Terrain::Cross h = terrain_.height_cross(s);
    const double inv = 1.0 / (2.0 * terrain_.params().sample_spacing_m());
    const double gx = (h.x_plus - h.x_minus) * inv, gz = (h.z_plus - h.z_minus) * inv;
    return farmable(h.centre, gx * gx + gz * gz);
}

Crop FieldMap::crop(FieldId f) const {
    const double u = hash_to_unit(hash_coords(static_cast<uint64_t>(terrain_.params().seed), HashPurpose::FieldCrop, f.cx, f.cz));
    for (const CropShare& c : kCropShares)
        if (u < c.cumulative) return c.crop;
    return Crop::Pasture;
}

glm::u8vec3 FieldMap::crop_color(FieldId f) const {
    const glm::vec3 base = kCropColor[static_cast<int>(crop(f))];
    // ±8% brightness per field, so neighbouring fields of one crop still read as two.
    const double u = hash_to_unit(hash_coords(static_cast<uint64_t>(terrain_.params().seed), HashPurpose::FieldCrop, f.cx, f.cz, 1));
    const double k = 0.92 + 0.16 * u;
    auto q = [&](float c) { return static_cast<uint8_t>(clamp01(c * k) * 255.0 + 0.5); };
    return {q(base.r), q(base.g), q(base.b)};
}

} // namespace patchwork
