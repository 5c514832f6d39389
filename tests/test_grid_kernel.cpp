// The triangulation's integer predicates (src/tile/cgal_cdt.hpp) against CGAL's own exact
// ones: the same sign for every configuration a grid makes, degenerate ones above all, in
// both the 64-bit and the 128-bit range. The triangulation is only the same as CGAL's
// would be if every sign is.
#include "../src/tile/cgal_cdt.hpp"  // first: it sets CGAL's allocator before any CGAL header

#include <gtest/gtest.h>

#include <vector>

using namespace patchwork;

namespace {

using Exact = CGAL::Exact_predicates_inexact_constructions_kernel;
using Point = Exact::Point_2;

// Every point of the square [-r, r]², scaled by `scale` and moved by `offset`.
std::vector<Point> window(int r, int scale, int offset) {
    std::vector<Point> out;
    for (int y = -r; y <= r; ++y)
        for (int x = -r; x <= r; ++x) out.emplace_back(offset + scale * x, offset + scale * y);
    return out;
}

// Counts the quadruples (triples) of `pts` whose sign differs from CGAL's exact kernel's, and
// how many of them were degenerate (0), so a test can also say it met the cases that matter.
struct Tally {
    long checked = 0, degenerate = 0, differ = 0;
};

Tally compare_in_circle(const std::vector<Point>& pts) {
    Tally t;
    const auto ours = cgal::GridKernel().side_of_oriented_circle_2_object();
    const auto theirs = Exact().side_of_oriented_circle_2_object();
    for (const Point& a : pts)
        for (const Point& b : pts)
            for (const Point& c : pts)
                for (const Point& d : pts) {
                    const CGAL::Oriented_side expect = theirs(a, b, c, d);
                    ++t.checked;
                    t.degenerate += expect == CGAL::ON_ORIENTED_BOUNDARY;
                    t.differ += ours(a, b, c, d) != expect;
                }
    return t;
}

Tally compare_orientation(const std::vector<Point>& pts) {
    Tally t;
    const auto ours = cgal::GridKernel().orientation_2_object();
    const auto theirs = Exact().orientation_2_object();
    for (const Point& a : pts)
        for (const Point& b : pts)
            for (const Point& c : pts) {
                const CGAL::Orientation expect = theirs(a, b, c);
                ++t.checked;
                t.degenerate += expect == CGAL::COLLINEAR;
                t.differ += ours(a, b, c) != expect;
            }
    return t;
}

} // namespace

TEST(GridKernel, InCircleHasCgalsSignOnEveryQuadrupleOfASmallWindow) {
    // 25 points: 390,625 ordered quadruples, repeated points, collinear triples and the
    // co-circular squares and rectangles of a grid among them.
    const Tally t = compare_in_circle(window(2, 1, 0));
    EXPECT_EQ(t.differ, 0) << "of " << t.checked;
    EXPECT_GT(t.degenerate, t.checked / 10);
}

TEST(GridKernel, InCircleHasCgalsSignWhereDifferencesNeedMoreThan64Bits) {
    // Spaced 9,000 apart (differences up to 36,000, past the 64-bit range's 2^13) around a
    // corner of a 2^24 grid, then Pythagorean points on one circle of radius 5·4,000.
    EXPECT_EQ(compare_in_circle(window(2, 9000, (1 << 24) - 20000)).differ, 0);
    const int k = 4000;
    const std::vector<Point> circle = {{5 * k, 0}, {4 * k, 3 * k}, {3 * k, 4 * k}, {0, 5 * k}, {-3 * k, 4 * k},
                                       {-5 * k, 0}, {0, -5 * k}, {4 * k, -3 * k}, {1, 1}, {5 * k + 1, 0}};
    const Tally t = compare_in_circle(circle);
    EXPECT_EQ(t.differ, 0);
    EXPECT_GT(t.degenerate, 8 * 8 * 8 * 8 / 2);  // the eight on the circle, in any order, are co-circular
}

TEST(GridKernel, OrientationHasCgalsSignOnEveryTriple) {
    EXPECT_EQ(compare_orientation(window(3, 1, 0)).differ, 0);
    EXPECT_EQ(compare_orientation(window(2, 9000, (1 << 24) - 20000)).differ, 0);
    const Tally t = compare_orientation(window(3, 1, -5));
    EXPECT_EQ(t.differ, 0);
    EXPECT_GT(t.degenerate, 0);
}
