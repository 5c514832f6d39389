// What the viewer streams per tile: the tile, and everything the GPU needs from it packed on
// the worker thread (cloud meshes from OpenVDB, interleaved vertex arrays, instance arrays),
// so that the main thread only copies bytes to the GPU (DESIGN.md §4: uploads within a budget).
#pragma once

#include "patchwork/instances.hpp"
#include "patchwork/terrain.hpp"
#include "patchwork/tile.hpp"

#include <array>
#include <vector>

namespace patchwork {

/// Flat-shaded vertices, 9 floats each: position, face normal, colour (sRGB in [0, 1]).
std::vector<float> pack_flat_vertices(const TileMesh& mesh);

struct ViewerTile {
    Tile tile;
    std::vector<float> terrain;  ///< pack_flat_vertices(tile.terrain)
    std::vector<float> water;
    /// Per instanced model kind: 8 floats per instance (position, scale, rotation quaternion x y z w).
    std::array<std::vector<float>, static_cast<size_t>(ModelKind::Cloud)> instances;
    struct Cloud {
        std::vector<float> vertices;  ///< pack_flat_vertices of its own mesh
        glm::vec3 position;
        glm::vec4 rotation;           ///< x y z w
        float scale;
    };
    std::vector<Cloud> clouds;

    size_t bytes() const;
};

/// Packs a tile for the viewer (meshes its clouds). Thread-safe.
ViewerTile pack_viewer_tile(Tile tile);

} // namespace patchwork
