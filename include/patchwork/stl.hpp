// Binary STL output (80-byte header, triangle count, then per triangle a normal, three
// vertices and a zero attribute word; little-endian floats).
#pragma once

#include <glm/vec3.hpp>

#include <cstdint>
#include <ostream>
#include <span>

namespace patchwork {

/// Writes the triangles `indices` (3 per triangle) over `positions`. Normals are computed from
/// the vertices (right-hand rule). The caller owns the stream (use an AtomicFile).
void write_binary_stl(std::ostream& out, std::span<const glm::vec3> positions, std::span<const uint32_t> indices);

} // namespace patchwork
