// GCC vector types (vector_size) of W lanes, for the kernels compiled once per instruction set
// (simd_level.hpp: W = 2 baseline, 4 AVX2, 8 AVX-512): the shape kernel and the triangle scan.
// Arithmetic on them is IEEE, lane by lane, in the order written, so a kernel gives the scalar
// path's bits. Helpers taking or returning them are always inlined into the per-level functions;
// a file using them silences GCC's -Wpsabi note, which is about calls that never happen.
#pragma once

#include <cstdint>

namespace patchwork {

template <int W>
struct Lanes {
    typedef double d __attribute__((vector_size(8 * W)));
    typedef int64_t i __attribute__((vector_size(8 * W)));
    typedef float f __attribute__((vector_size(4 * W)));
    // The same, for loads and stores at any address (element alignment only).
    typedef double du __attribute__((vector_size(8 * W), aligned(8), may_alias));
    typedef float fu __attribute__((vector_size(4 * W), aligned(4), may_alias));
};

/// v in every lane.
template <int W>
[[gnu::always_inline]] inline typename Lanes<W>::d splat(double v) {
    typename Lanes<W>::d r;
    for (int k = 0; k < W; ++k) r[k] = v;
    return r;
}

} // namespace patchwork
