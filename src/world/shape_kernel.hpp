// The terrain's height shaping (Terrain::shape) over a strip of samples, vectorised: the batch
// path's second half, after the two noise fields.
#pragma once

#include <cstddef>

namespace patchwork {

/// The world's constants of Terrain::shape, as it computes them.
struct ShapeConstants {
    double detail_scale = 0.0, biome_scale = 0.0;  ///< 0.5 * the stretch of each field
    double hill_height_m = 0.0, mountain_height_m = 0.0, land_base_m = 0.0, sea_depth_m = 0.0;
    double mountain_lo = 0.0, mountain_hi = 0.0;    ///< the mountain smoothstep's edges
    double water_lo = 0.0, water_hi = 0.0;          ///< the water smoothstep's edges
    double redistribution = 1.0;                    ///< in [0.25, 8] (validated)
    double water_level_m = 0.0, scale_y = 1.0;
};

/// out[k] = float(Terrain::shape(detail[k], biome[k])) for k < n, with the same bits, in
/// vectors of the width simd_level() gives. Every operation is the scalar path's, in its
/// order, on each lane (the power function as det_pow computes it: see shape_kernel.cpp).
void shape_strip(const ShapeConstants& c, size_t n, const double* detail, const double* biome, float* out);

/// out[k] = det_pow(x[k], y) for x[k] = 0 or in [2^-54, 1] and y in [0.25, 8] (what the shape
/// meets), with the same bits, vectorised as shape_strip is: the part of it that works on the
/// numbers' bits, open to the tests on its own.
void det_pow_strip(size_t n, const double* x, double y, double* out);

} // namespace patchwork
