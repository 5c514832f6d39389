// The terrain's height shaping: h from the two noise fields (the detail fBm and the biome filter),
// written once as a kernel over vectors of W lanes, W = 1 for one sample (the scalar path) and
// 2, 4 or 8 for the batch path's strips.
#pragma once

#include "patchwork/terrain.hpp"

#include <cstddef>

namespace patchwork {

/// h from the two noise fields at one sample (Terrain::height_at's last step): the kernel below
/// at a width of one lane, so the scalar path and the strips are one formula.
double shape_one(const ShapeConstants& c, double detail, double biome);

/// The weights of land over water and of mountains over hills that shape_one gives a biome
/// value (the same bits).
struct ShapeWeights {
    double land, mountains;
};
ShapeWeights shape_weights_one(const ShapeConstants& c, double biome);

/// out[k] = float(shape_one(c, detail[k], biome[k])) for k < n, with the same bits, in vectors
/// of the width simd_level() gives: every lane does the operations of the one-lane case in its
/// order (the power function as det_pow computes it: see shape_kernel.cpp).
void shape_strip(const ShapeConstants& c, size_t n, const double* detail, const double* biome, float* out);

/// out[k] = det_pow(x[k], y) for x[k] = 0 or in [2^-54, 1] and y in [0.25, 8] (what the shape
/// meets), with the same bits, vectorised as shape_strip is: the part of it that works on the
/// numbers' bits, open to the tests on its own.
void det_pow_strip(size_t n, const double* x, double y, double* out);

} // namespace patchwork
