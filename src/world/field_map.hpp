// FieldMap: the patchwork of fields, a global, pure function of world position
// (DESIGN.md §1: field_at(x, z)).
//
// Method: a Voronoi diagram (Voronoi, 1908) of one seed per cell of a jittered grid (Worley,
// "A cellular texture basis function", SIGGRAPH 1996). The grid is measured in samples: a cell
// is cell_samples = round(fields.cell_size_m / spacing) samples wide, and cell (cx, cz) has its
// seed at ((cx + 0.5 + jitter (u - 0.5)) cell_samples, …) with u from counter-based hashing of
// (seed, cx, cz). With jitter <= 0.5 every seed stays in the middle half of its cell, so the
// nearest seed to any point is always among the 3×3 cells around it (exact, not a heuristic).
// Cell indices are integers and distances are taken relative to the point's own cell, so a
// field far from the origin is as exact as one at it.
//
// A field is farmland when the terrain at its seed lies between fields.shore_m and
// fields.max_height_m above the water and is no steeper than fields.max_gradient; farmland
// gets a crop from the field's hash (pasture most often).
#pragma once

#include "patchwork/terrain.hpp"
#include "patchwork/tile_coord.hpp"

#include <glm/gtc/type_precision.hpp>

#include <compare>
#include <cstdint>

namespace patchwork {

/// A field: the grid cell of its seed.
struct FieldId {
    int64_t cx = 0;
    int64_t cz = 0;
    friend auto operator<=>(const FieldId&, const FieldId&) = default;
};

enum class Crop : uint8_t { Pasture, Meadow, Wheat, Barley, Rapeseed, Fallow, Ploughed, Count };

/// Lower-case crop name ("pasture", ...).
const char* crop_name(Crop crop);

class FieldMap {
public:
    /// Keeps a reference to `terrain` (which must outlive the map).
    explicit FieldMap(const Terrain& terrain);

    /// Cell width in samples (>= 2).
    int64_t cell_samples() const { return cell_; }

    /// The field's seed: integer global sample index plus a fraction in [0, 1).
    SamplePos seed(FieldId f) const;

    /// The field containing a position (nearest seed; ties go to the smaller (cz, cx)).
    FieldId field_at(const SamplePos& p) const;

    /// Whether the field is farmland (cost: five height evaluations at its seed).
    bool is_farmland(FieldId f) const;

    /// The field's crop (meaningful for farmland).
    Crop crop(FieldId f) const;

    /// The sRGB colour of the field's crop, with a small per-field variation in shade.
    glm::u8vec3 crop_color(FieldId f) const;

    /// The world's water level in metres (farmland is painted only above it).
    double water_level_m() const { return terrain_.params().water.level_m; }

    /// Whether ground at height_m (metres) with gradient² = gradient2 qualifies as farmland.
    bool farmable(double height_m, double gradient2) const;

    /// Squared distance in samples² from p to a seed s.
    static double distance2(const SamplePos& p, const SamplePos& s) {
        // Integer parts first: they are small near p, so the doubles stay exact far from the origin.
        const double dx = static_cast<double>(s.ix - p.ix) + (s.fx - p.fx);
        const double dz = static_cast<double>(s.iz - p.iz) + (s.fz - p.fz);
        return dx * dx + dz * dz;
    }

    /// field_at with the seeds supplied by seed_of(FieldId) (a cache of seed()): the one
    /// definition of the nearest-seed rule, so cached and uncached look-ups agree to the bit.
    ///
    /// A neighbour cell whose seed cannot come as near as the best so far is not asked for its
    /// seed: seeds lie in [seed_lo_, seed_hi_] of their cell on both axes, so the gap from p to
    /// that band bounds the distance from below. Rounding makes the computed bound and the
    /// computed distance differ from the true ones by a few ulps (about 1e-15 of them); a cell
    /// is skipped only where its bound exceeds the best by 1e-9 of the best plus 1e-9 samples²,
    /// so its computed distance is above the best: it could neither be nearer nor tie, and the
    /// result is the full 3×3 search's, bit for bit, for 1.8 seeds a look-up on average instead
    /// of ten (uniformly random points of the default world).
    template <class SeedOf>
    FieldId nearest(const SamplePos& p, SeedOf&& seed_of) const {
        const int64_t cx = floor_div(p.ix, cell_), cz = floor_div(p.iz, cell_);
        FieldId best{cx, cz};
        double best_d = distance2(p, seed_of(best));
        // p within its cell, and its gap to the seed band of the cell before, its own and the next.
        const double c = static_cast<double>(cell_);
        const double lx = static_cast<double>(p.ix - cx * cell_) + p.fx, lz = static_cast<double>(p.iz - cz * cell_) + p.fz;
        const double gap_x[3] = {lx + c - seed_hi_, lx < seed_lo_ ? seed_lo_ - lx : (lx > seed_hi_ ? lx - seed_hi_ : 0.0),
                                 c + seed_lo_ - lx};
        const double gap_z[3] = {lz + c - seed_hi_, lz < seed_lo_ ? seed_lo_ - lz : (lz > seed_hi_ ? lz - seed_hi_ : 0.0),
                                 c + seed_lo_ - lz};
        for (int64_t dz = -1; dz <= 1; ++dz)
            for (int64_t dx = -1; dx <= 1; ++dx) {
                if (dx == 0 && dz == 0) continue;  // asked first
                const double gx = gap_x[dx + 1], gz = gap_z[dz + 1];
                if (gx * gx + gz * gz > best_d * (1.0 + 1e-9) + 1e-9) continue;
                const FieldId f{cx + dx, cz + dz};
                const double d = distance2(p, seed_of(f));
                if (d < best_d || (d == best_d && FieldId{f.cz, f.cx} < FieldId{best.cz, best.cx})) best_d = d, best = f;
            }
        return best;
    }

    /// Floor of a / b for b > 0.
    static int64_t floor_div(int64_t a, int64_t b) {
        const int64_t q = a / b;
        return (a % b != 0 && a < 0) ? q - 1 : q;
    }

private:
    const Terrain& terrain_;
    int64_t cell_ = 0;
    double jitter_ = 0.0;
    // Where a seed may lie in its cell, in samples from the cell's lower edge, on either axis
    // ((0.5 ± jitter / 2) cells), widened by a millionth of a sample against rounding.
    double seed_lo_ = 0.0, seed_hi_ = 0.0;
};

} // namespace patchwork
