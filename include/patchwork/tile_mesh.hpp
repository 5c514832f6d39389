// TileMesh: a flat-shaded triangle mesh stored relative to its tile's origin.
#pragma once

#include <glm/vec3.hpp>
#include <glm/gtc/type_precision.hpp>

#include <cstdint>
#include <vector>

namespace patchwork {

struct TileMesh {
    /// Vertex positions in metres relative to the tile origin (x, z in [0, tile size]); y up.
    std::vector<glm::vec3> positions;
    /// Three vertex indices per triangle. Front faces point up: (b-a)×(c-a) has positive y,
    /// i.e. counter-clockwise seen from above (OpenGL's default front face).
    std::vector<uint32_t> indices;
    /// One unit normal per triangle (flat shading).
    std::vector<glm::vec3> face_normals;
    /// One sRGB colour per triangle.
    std::vector<glm::u8vec3> face_colors;
    /// Optional (water): one sRGB colour per vertex, for a smooth tint where a renderer can
    /// interpolate; empty otherwise. Vertices at the same place have the same colour, across
    /// quads and tiles.
    std::vector<glm::u8vec3> vertex_colors;
    /// The first border_vertex_count vertices are the border chain (terrain only; 0 for water).
    uint32_t border_vertex_count = 0;
    /// Per border vertex (terrain only), metres: its height on the next coarser level's edge
    /// polyline where it lies on that level's lattice lines, else its own y (BorderPoints).
    /// The stitcher puts it in place of y where a coarser tile is drawn beside (DESIGN.md §8).
    std::vector<float> border_coarse_heights;

    size_t triangle_count() const { return indices.size() / 3; }
    void clear() {
        positions.clear();
        indices.clear();
        face_normals.clear();
        face_colors.clear();
        vertex_colors.clear();
        border_vertex_count = 0;
        border_coarse_heights.clear();
    }
};

} // namespace patchwork
