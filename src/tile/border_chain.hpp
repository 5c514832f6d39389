// The closed border chain of a grid region from the points chosen on its four sides: the one
// walk that tiles (border.cpp) and mesh-image's blocks (image_mesher.cpp) share, so both hand
// the mesher the same orientation and the same corner rule.
#pragma once

#include <cstddef>
#include <span>

namespace patchwork {

/// Calls emit(i, j) for each point of the closed chain around the samples [0, w] × [0, h],
/// counter-clockwise in (i, j): bottom (j = 0) from left to right, right (i = w) from bottom to
/// top, top (j = h) from right to left, left (i = 0) from top to bottom. Each side's positions
/// are its chosen points in increasing order along it, both corners included (as the 1-D greedy
/// rule returns them); each corner is emitted once, as the first point of the side it starts.
template <class Emit>
void walk_border_chain(int w, int h, std::span<const int> bottom, std::span<const int> right, std::span<const int> top,
                       std::span<const int> left, Emit&& emit) {
    for (size_t a = 0; a + 1 < bottom.size(); ++a) emit(bottom[a], 0);
    for (size_t a = 0; a + 1 < right.size(); ++a) emit(w, right[a]);
    for (size_t a = top.size() - 1; a > 0; --a) emit(top[a], h);
    for (size_t a = left.size() - 1; a > 0; --a) emit(0, left[a]);
}

} // namespace patchwork
