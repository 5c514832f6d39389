// The greedy mesher's inner loop: a triangle's worst sample against the plane through its
// corners. Vectorised per instruction set (simd_level.hpp): each sample's error is the plain
// loop's operations (no contraction, no reassociation), the maximum of exact values is exact,
// and ties go to the first sample in row order on every level, so every level returns the
// plain loop's sample and error, bit for bit (tests/tile/test_adaptive.cpp checks each level).
#pragma once

#include "tile/grid_view.hpp"

#include <glm/vec2.hpp>

namespace patchwork {

/// The worst interior sample of a triangle and its error.
struct TriangleWorst {
    double error = -1.0;  ///< -1: no interior sample inside
    int x = 0, y = 0;
};

/// Over the samples of `g` inside the counter-clockwise triangle p0 p1 p2 (its edges included)
/// and off the grid's outer rows and columns: the largest |height - plane through the three
/// corners' heights|, and the first sample in row-major order with that error. A triangle of
/// area 1/2 or less has none (Pick's theorem: no lattice point but its corners).
/// The grid has fewer than 2^32 samples (greedy_mesh's grids: below 32768 a side).
TriangleWorst worst_in_triangle(const GridView& g, glm::ivec2 p0, glm::ivec2 p1, glm::ivec2 p2);

/// worst_in_triangle for the SIMD level in force and this grid's size, as a function to call
/// directly: a mesher scans tens of thousands of triangles, and choosing the level on every
/// call was a few percent of its instructions. Valid until set_simd_level changes the level.
using WorstInTriangleFn = TriangleWorst (*)(const GridView& g, glm::ivec2 p0, glm::ivec2 p1, glm::ivec2 p2);
WorstInTriangleFn worst_in_triangle_for(const GridView& g);

/// The same, one sample at a time: the reference the vectorised levels must match (tests).
TriangleWorst worst_in_triangle_scalar(const GridView& g, glm::ivec2 p0, glm::ivec2 p1, glm::ivec2 p2);

} // namespace patchwork
