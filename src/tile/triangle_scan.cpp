// worst_in_triangle: the rows of the triangle found exactly by integer edge stepping, then the
// samples of each row in GCC vector types of 2, 4 or 8 doubles, compiled per instruction set
// (simd_level.hpp); a triangle at most two vectors wide instead takes whole vectors a row, their
// lanes chosen by the edges' integer functions (the same samples). Each lane keeps its own worst
// error and the first sample index that reached it; the triangle's worst is the largest lane
// and, among lanes that equal it, the smallest index: the plain loop's first sample with the
// largest error. The lane helpers are always inlined into the per-level functions, so GCC's
// note on passing wide vectors between functions never applies.
#pragma GCC diagnostic ignored "-Wpsabi"

#include "tile/triangle_scan.hpp"

#include "core/simd_level.hpp"
#include "core/vector_lanes.hpp"

#include <algorithm>
#include <cassert>
#include <cmath>
#include <cstdint>
#include <cstddef>

namespace patchwork {

namespace {

// One edge's bound on the rows: floor(N / d) = q with remainder r in [0, d), carried from row
// to row by + dq, + dr (for_each_row says what N is). Without a branch: whether the remainder
// wraps follows the edge's slope, which no predictor guesses, and the mispredictions were a
// third of the scan (2.7 -> 2.0 ms over a mountain tile's 12,320 scans).
struct EdgeStep {
    int64_t q, r, dq, dr, d;
    [[gnu::always_inline]] void next_row() {
        q += dq;
        r += dr;
        const int64_t wrap = -static_cast<int64_t>(r >= d);  // all ones where r wraps
        q -= wrap;
        r -= d & wrap;
    }
};

// q = floor(n / d) and r = n - q d, in [0, d), for d > 0 and |n| < 2^52, without an integer
// division or a branch (the sign of n follows the edge's direction: unpredictable). The double
// quotient lies between floor(n / d) and the next integer, both included, so its truncation is
// one of those two and one step corrects it.
[[gnu::always_inline]] inline void floor_divide(int64_t n, int64_t d, int64_t& q, int64_t& r) {
    q = static_cast<int64_t>(static_cast<double>(n) / static_cast<double>(d));
    r = n - q * d;
    const int64_t under = -static_cast<int64_t>(r < 0);  // all ones where q is one too many
    q += under;
    r += d & under;
}

// The plane through a triangle's corners: height z0 + A (x - p0.x) + B (y - p0.y).
struct RowPlane {
    double z0, A, B;
    glm::ivec2 p0;
};

// A triangle's edge a→b (dy != 0) and its bound on row y, floor(N / |dy|) with
// N = a.x dy + (y - a.y) dx (see for_each_row), carried from row y0 on.
struct Edge {
    glm::ivec2 a;
    int64_t dx, dy;
};
[[gnu::always_inline]] inline EdgeStep step_from(const Edge& e, int y0) {
    EdgeStep s;
    s.d = e.dy > 0 ? e.dy : -e.dy;
    floor_divide(e.a.x * e.dy + (y0 - e.a.y) * e.dx, s.d, s.q, s.r);
    floor_divide(e.dx, s.d, s.dq, s.dr);  // N grows by dx a row
    return s;
}

// The rows y0..y1 between one right edge and one left edge.
template <class Rows>
[[gnu::always_inline]] inline void scan_rows(const GridView& g, int y0, int y1, EdgeStep& right, EdgeStep& left,
                                             const RowPlane& p, Rows& rows) {
    for (int y = y0; y <= y1; ++y) {
        const int64_t hi = std::min<int64_t>(g.width - 2, right.q), lo = std::max<int64_t>(1, -left.q);
        right.next_row();
        left.next_row();
        rows(y, lo, hi, p.z0 + p.B * (y - p.p0.y) - p.A * p.p0.x, p.A);
    }
}

// Calls rows(y, lo, hi, base, slope) for each row y of the triangle's interior samples, x in
// [lo, hi], with the plane's height at (x, y) being base + slope * x.
template <class Rows>
[[gnu::always_inline]] inline void for_each_row(const GridView& g, glm::ivec2 p0, glm::ivec2 p1, glm::ivec2 p2, Rows& rows) {
    const int64_t det = orient(p0, p1, p2);
    if (det <= 1) return;
    // The plane through the three corners, relative to p0 (its error at the corners is rounding
    // only, ~1e-16 of the heights; the mesher never inserts a corner).
    const double z0 = g.at(p0.x, p0.y);
    const double dz1 = g.at(p1.x, p1.y) - z0, dz2 = g.at(p2.x, p2.y) - z0;
    const double inv = 1.0 / static_cast<double>(det);
    const double A = (dz1 * (p2.y - p0.y) - dz2 * (p1.y - p0.y)) * inv;
    const double B = (dz2 * (p1.x - p0.x) - dz1 * (p2.x - p0.x)) * inv;

    // Interior samples only: the border is fixed. Each row's span inside the triangle is
    // exact: an edge a→b bounds the row at N / dy with N = a.x dy + (y - a.y) dx; an upward
    // edge (dy > 0) bounds it on the right (x <= floor), a downward one on the left
    // (x >= ceil). floor(N / |dy|) is carried from row to row as quotient and remainder, so a
    // row costs a few additions (rows average ~3 samples late in a run, so this matters more
    // than the samples). Horizontal edges of a counter-clockwise triangle exclude no row of its
    // bounding box.
    const int ylo = std::max({1, std::min({p0.y, p1.y, p2.y})});
    const int yhi = std::min({g.height - 2, std::max({p0.y, p1.y, p2.y})});
    if (ylo > yhi) return;
    const glm::ivec2 corner[3] = {p0, p1, p2};
    // Triangles at most two vectors wide (most, late in a mesh) take the vectors' own path.
    // Its vectors read from column xlo <= width - 2 up to xlo + KW - 1: past the row's end by
    // at most KW - 2 samples, inside the next row (y <= height - 2) where the grid is at least
    // that wide (one vector: width >= 8 >= W, worst_in_triangle_for's bound; two: checked).
    const RowPlane plane{z0, A, B, p0};
    if constexpr (Rows::kNarrowWidth > 0) {
        constexpr int W = Rows::kNarrowWidth;
        const int xlo = std::max({1, std::min({p0.x, p1.x, p2.x})});
        const int xhi = std::min({g.width - 2, std::max({p0.x, p1.x, p2.x})});
        if (xhi - xlo < W) return rows.template narrow<1>(ylo, yhi, xlo, xhi, corner, plane);
        if (xhi - xlo < 2 * W && g.width >= 2 * W + 2) return rows.template narrow<2>(ylo, yhi, xlo, xhi, corner, plane);
    }
    // Right bounds (upward edges) and left bounds (downward ones). A counter-clockwise triangle
    // has one of one kind and one or two of the other.
    Edge right[2], left[2];
    int nr = 0, nl = 0;
    for (int e = 0; e < 3; ++e) {
        const glm::ivec2 a = corner[e], b = corner[(e + 1) % 3];
        const int64_t dx = b.x - a.x, dy = b.y - a.y;
        if (dy == 0) continue;
        assert((dy > 0 ? nr : nl) < 2 && "worst_in_triangle: three edges of one kind (not a counter-clockwise triangle)");
        if ((dy > 0 ? nr : nl) == 2) return;  // and in a build without assertions, nothing to scan
        (dy > 0 ? right[nr++] : left[nl++]) = {a, dx, dy};
    }
    if (nr == 1 && nl == 1) {
        EdgeStep r = step_from(right[0], ylo), l = step_from(left[0], ylo);
        return scan_rows(g, ylo, yhi, r, l, plane, rows);
    }
    // Two edges on one side meet at the middle corner, where both bound its row at its column:
    // the lower bounds the rows up to it, the upper those above it (inside its span each is
    // the nearer of the two), so a row steps two edges, not three. An upward edge's lower end
    // is a, a downward one's b.
    const bool two_right = nr == 2;
    const Edge* pair = two_right ? right : left;
    const auto low_end = [&](const Edge& e) { return two_right ? e.a.y : e.a.y + static_cast<int>(e.dy); };
    const bool first_lower = low_end(pair[0]) < low_end(pair[1]);
    const Edge& lower = pair[first_lower ? 0 : 1];
    const Edge& upper = pair[first_lower ? 1 : 0];
    const int middle = low_end(upper);
    EdgeStep single = step_from(two_right ? left[0] : right[0], ylo), part = step_from(lower, ylo);
    const int split = std::min(middle, yhi);
    if (two_right) scan_rows(g, ylo, split, part, single, plane, rows);
    else scan_rows(g, ylo, split, single, part, plane, rows);
    const int above = std::max(middle + 1, ylo);  // single has been stepped to this row
    if (above > yhi) return;
    part = step_from(upper, above);
    if (two_right) scan_rows(g, above, yhi, part, single, plane, rows);
    else scan_rows(g, above, yhi, single, part, plane, rows);
}

struct ScalarRows {
    static constexpr int kNarrowWidth = 0;  // row spans only: the reference
    const GridView& g;
    TriangleWorst best;
    void operator()(int y, int64_t lo, int64_t hi, double base, double slope) {
        const float* row = g.data + static_cast<size_t>(y) * g.stride;
        for (int64_t x = lo; x <= hi; ++x) {
            const double e = std::abs(static_cast<double>(row[x]) - (base + slope * static_cast<double>(x)));
            if (e > best.error) best = {e, static_cast<int>(x), y};
        }
    }
};

// A row's samples W at a time. The last vector of a row reads up to W - 1 samples past its
// end (lanes beyond hi are dropped): hi <= width - 2 and y <= height - 2, so they lie in this
// row or the next, inside the grid, wherever width >= W.
template <int W>
struct VectorRows {
    using D = typename Lanes<W>::d;
    using I = typename Lanes<W>::i;
    using FU = typename Lanes<W>::fu;

    const GridView& g;
    const D none = splat<W>(-1.0);  // the error of a lane past the row's end
    D worst = none, lane_x;
    I first, lane;

    [[gnu::always_inline]] explicit VectorRows(const GridView& grid) : g(grid) {
        for (int k = 0; k < W; ++k) first[k] = 0, lane_x[k] = k, lane[k] = k;
    }
    // One vector of samples: heights h at columns xs (index `index` for the first lane), the
    // lanes in `inside` taken, the others counting as no sample.
    [[gnu::always_inline]] void take(const float* h_at, D xs, double base, double slope, I inside, int64_t index) {
        const D h = __builtin_convertvector(*reinterpret_cast<const FU*>(h_at), D);
        const D d = h - (base + slope * xs);
        D e = (D)((I)d & INT64_MAX);  // |d|: the sign bit cleared, as std::abs does
        e = inside ? e : none;
        const I better = e > worst;
        worst = better ? e : worst;
        first = better ? index + lane : first;
    }
    [[gnu::always_inline]] void operator()(int y, int64_t lo, int64_t hi, double base, double slope) {
        const float* row = g.data + static_cast<size_t>(y) * g.stride;
        const int64_t row_start = static_cast<int64_t>(y) * g.width;
        const double last = static_cast<double>(hi);
        for (int64_t x = lo; x <= hi; x += W) {
            const D xs = static_cast<double>(x) + lane_x;  // exact: small integers
            take(row + x, xs, base, slope, xs <= last, row_start + x);
        }
    }
    // A triangle whose columns (inside the grid's interior) fit in K vectors: each row is K
    // vectors from column xlo, their lanes inside the triangle chosen by the edges' functions
    // E(x, y) = (a.x - x) dy + (y - a.y) dx >= 0 (x at most the right edges' floor and at least
    // the left edges' ceiling, as in for_each_row: the same samples; a horizontal edge's is
    // never negative on the triangle's rows). A row costs a few vector additions and a mask a
    // vector, where stepping the edges' quotients cost some fifty instructions; late in a mesh
    // most triangles are this narrow (three or more vectors a row gave more instructions: a
    // triangle fills half its box). The samples' errors and their order are the row spans'
    // own, so the result is theirs.
    static constexpr int kNarrowWidth = W;
    template <int K>  // vectors a row
    [[gnu::always_inline]] void narrow(int ylo, int yhi, int xlo, int xhi, const glm::ivec2* corner, const RowPlane& p) {
        I edge[3], step[3], next_chunk[3];
        for (int e = 0; e < 3; ++e) {
            const glm::ivec2 a = corner[e], b = corner[(e + 1) % 3];
            const int64_t dx = b.x - a.x, dy = b.y - a.y;
            const int64_t at_xlo = (a.x - static_cast<int64_t>(xlo)) * dy + (ylo - a.y) * dx;
            for (int k = 0; k < W; ++k) edge[e][k] = at_xlo - k * dy, step[e][k] = dx, next_chunk[e][k] = W * dy;
        }
        const D xs = static_cast<double>(xlo) + lane_x;  // exact: small integers
        for (int y = ylo; y <= yhi; ++y) {
            const float* row = g.data + static_cast<size_t>(y) * g.stride + xlo;
            const double base = p.z0 + p.B * (y - p.p0.y) - p.A * p.p0.x, slope = p.A;
            const int64_t at = static_cast<int64_t>(y) * g.width + xlo;
            I chunk[3] = {edge[0], edge[1], edge[2]};
            for (int c = 0; c < K; ++c) {
                const D cx = xs + static_cast<double>(c * W);
                const I inside = (cx <= static_cast<double>(xhi)) & ((chunk[0] | chunk[1] | chunk[2]) >= 0);
                for (int e = 0; e < 3; ++e) chunk[e] -= next_chunk[e];
                take(row + c * W, cx, base, slope, inside, at + c * W);
            }
            for (int e = 0; e < 3; ++e) edge[e] += step[e];
        }
    }
    [[gnu::always_inline]] TriangleWorst result() const {
        double m = -1.0;
        for (int k = 0; k < W; ++k) m = worst[k] > m ? worst[k] : m;
        if (m < 0.0) return {};
        int64_t at = INT64_MAX;
        for (int k = 0; k < W; ++k)
            if (worst[k] == m && first[k] < at) at = first[k];
        // at < width * height < 2^30 (greedy_mesh's bound): a 32-bit division, several times
        // quicker than a 64-bit one on the x86-64 cores at hand.
        const uint32_t index = static_cast<uint32_t>(at), width = static_cast<uint32_t>(g.width);
        return {m, static_cast<int>(index % width), static_cast<int>(index / width)};
    }
};

template <int W>
[[gnu::always_inline]] inline TriangleWorst worst_vector(const GridView& g, glm::ivec2 p0, glm::ivec2 p1, glm::ivec2 p2) {
    VectorRows<W> rows(g);
    for_each_row(g, p0, p1, p2, rows);
    return rows.result();
}

TriangleWorst worst_baseline(const GridView& g, glm::ivec2 p0, glm::ivec2 p1, glm::ivec2 p2) {
    return worst_vector<2>(g, p0, p1, p2);
}
#if defined(PATCHWORK_SIMD_X86)
PATCHWORK_TARGET_AVX2 TriangleWorst worst_avx2(const GridView& g, glm::ivec2 p0, glm::ivec2 p1, glm::ivec2 p2) {
    return worst_vector<4>(g, p0, p1, p2);
}
PATCHWORK_TARGET_AVX512 TriangleWorst worst_avx512(const GridView& g, glm::ivec2 p0, glm::ivec2 p1, glm::ivec2 p2) {
    return worst_vector<8>(g, p0, p1, p2);
}
#endif

} // namespace

TriangleWorst worst_in_triangle_scalar(const GridView& g, glm::ivec2 p0, glm::ivec2 p1, glm::ivec2 p2) {
    ScalarRows rows{g, {}};
    for_each_row(g, p0, p1, p2, rows);
    return rows.best;
}

WorstInTriangleFn worst_in_triangle_for(const GridView& g) {
    if (g.width < 8) return worst_in_triangle_scalar;  // vectors would read past the grid
    return kernel_for_level<WorstInTriangleFn>(PATCHWORK_KERNELS(worst));
}

TriangleWorst worst_in_triangle(const GridView& g, glm::ivec2 p0, glm::ivec2 p1, glm::ivec2 p2) {
    return worst_in_triangle_for(g)(g, p0, p1, p2);
}

} // namespace patchwork
