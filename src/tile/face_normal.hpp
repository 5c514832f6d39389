// face_normal: a triangle's unit normal, the one definition the shading, the level-of-detail
// stitcher, the models, the STL writer and the tiles' compact encoding share. The compact
// encoding leaves normals out where they equal this function of the stored corners and the
// decoder recomputes them with it, so it must give the same bits everywhere: IEEE double
// arithmetic and sqrt only (no contraction, no libm function beyond sqrt).
#pragma once

#include <glm/vec3.hpp>

namespace patchwork {

/// Unit normal of triangle (a, b, c): normalize((b-a)×(c-a)), computed in double; (0, 1, 0) for
/// a degenerate triangle.
glm::vec3 face_normal(const glm::vec3& a, const glm::vec3& b, const glm::vec3& c);

} // namespace patchwork
