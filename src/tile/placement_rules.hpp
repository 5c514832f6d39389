// The numbers that decide where the scatter stage puts hedgerow trees, scattered trees, sheep and
// clouds, and how each object's random draws are taken from its hash. The world's parameters
// (WorldParams::objects: spacings, densities, chances) are the user's; these are the generator's
// own, fixed by kGeneratorVersion: changing one changes tile content, so the golden table fails
// until the version is bumped.
//
// Units: metres where a name ends in _m, the grid's samples where it ends in _samples, rise over
// run for slopes, fractions of the named quantity otherwise. A "draw" is a uniform number in
// [0, 1) (hash_to_unit); draw k of an object whose hash is h is hash_to_unit(h) for k = 0 and
// hash_to_unit(mix64(h + k - 1)) after it: one independent stream per purpose below.
#pragma once

#include "patchwork/hash.hpp"

#include <cstdint>

namespace patchwork {

/// Draw k (see the header comment) of an object whose hash is h.
inline uint64_t draw_bits(uint64_t h, int k) { return k == 0 ? h : mix64(h + static_cast<uint64_t>(k - 1)); }
inline double draw(uint64_t h, int k) { return hash_to_unit(draw_bits(h, k)); }

struct PlacementRules {
    struct Hedgerow {
        /// A gate leaves out a whole run of this many trees (the chance is objects.gate_chance).
        int64_t gate_run_trees = 6;
        /// A tree's shift along its boundary from the middle of its slot: draw − 0.5 times this,
        /// in slots (objects.hedgerow_spacing_m).
        double jitter_along_slots = 0.5;
        /// Its offset across the boundary: draw − 0.5 times this, in the grid's samples (so at
        /// most 1/8 sample either side).
        double jitter_across_samples = 0.25;
        double scale_min = 0.8, scale_spread = 0.4;  ///< scale = scale_min + draw × scale_spread
        /// The draws of a tree's hash.
        enum Draws { kAlong = 0, kAcross = 1, kYaw = 2 };  // kAlong is also the scale's draw
    } hedgerow;

    struct Trees {
        /// The forest mask: an fBm of this many octaves, each of wavelength / lacunarity and
        /// amplitude × gain, over objects.forest_wavelength_m; the mask is smoothstep(mask_lo,
        /// mask_hi, fBm), full forest above mask_hi.
        int forest_octaves = 3;
        double forest_lacunarity = 2.0, forest_gain = 0.5;
        double mask_lo = -0.2, mask_hi = 0.3;
        /// No tree on ground steeper than this (rise over run).
        double max_slope = 0.8;
        /// Above this fraction of the snow line only this share of the forest grows (thinner
        /// woods towards the peaks).
        double sparse_above_snow_line = 0.5, sparse_share = 0.3;
        /// Conifers everywhere above this fraction of the snow line, and this share of the
        /// trees below it; round trees otherwise.
        double conifer_above_snow_line = 0.3, conifer_share = 0.2;
        double scale_min = 0.75, scale_spread = 0.6;  ///< scale = scale_min + draw × scale_spread
        enum Draws { kX = 0, kZ = 1, kChance = 2, kKind = 3, kYaw = 4, kScale = 5 };
    } trees;

    struct Flock {
        /// Candidates tried per sheep wanted: a flock stops at its size or after this many.
        int64_t tries_per_sheep = 4;
        /// A sheep's offset from its pasture's seed, along each axis: the sum of two draws minus
        /// one (a triangle distribution, thinning out towards the edge) times this, in field
        /// cells (fields.cell_size_m).
        double spread_cells = 0.35;
        double scale_min = 0.9, scale_spread = 0.2;  ///< scale = scale_min + draw × scale_spread
        enum Draws { kX0 = 0, kX1 = 1, kZ0 = 2, kZ1 = 3, kYaw = 4, kScale = 5 };
    } flock;

    struct Clouds {
        /// Candidates per level-0 tile, each kept with chance objects.clouds_per_tile / this, so
        /// that the mean is objects.clouds_per_tile (at most this many a tile).
        int64_t candidates_per_tile = 2;
        /// Height above the water: objects.cloud_height_m × (height_min + draw × height_spread).
        double height_min = 0.85, height_spread = 0.3;
        double scale_min = 0.8, scale_spread = 0.5;  ///< scale = scale_min + draw × scale_spread
        enum Draws { kKeep = 0, kX = 1, kZ = 2, kHeight = 3, kYaw = 4, kScale = 5, kShape = 6 };
    } clouds;
};

/// The rules of this generator version.
inline constexpr PlacementRules kPlacementRules{};

} // namespace patchwork
