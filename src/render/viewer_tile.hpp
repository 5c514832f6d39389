// What the viewer streams per tile: the tile, and everything the GPU needs from it packed on
// the worker thread (interleaved vertex arrays, instance arrays),
// so that the main thread only copies bytes to the GPU (DESIGN.md §4: uploads within a budget).
#pragma once

#include "patchwork/instances.hpp"
#include "patchwork/terrain.hpp"
#include "patchwork/tile.hpp"

#include <array>
#include <vector>

namespace patchwork {

/// A flat-shaded vertex as the GPU takes it, 20 bytes: position (metres), the face normal as
/// signed 10:10:10:2 (GL_INT_2_10_10_10_REV, normalised) and the colour as sRGB bytes. Small
/// vertices keep the main thread's per-frame uploads short.
struct PackedVertex {
    float x, y, z;
    uint32_t normal;
    uint8_t r, g, b, a;
};
static_assert(sizeof(PackedVertex) == 20, "PackedVertex must be tightly packed");

/// Three PackedVertex per triangle.
std::vector<PackedVertex> pack_flat_vertices(const TileMesh& mesh);

struct ViewerTile {
    Tile tile;
    std::vector<PackedVertex> terrain;  ///< pack_flat_vertices(tile.terrain)
    std::vector<PackedVertex> water;
    /// Per instanced model kind: 8 floats per instance (position, scale, rotation quaternion x y z w).
    std::array<std::vector<float>, static_cast<size_t>(ModelKind::Cloud)> instances;
    // Clouds are not packed here: the viewer's sky (cloud_sky.hpp) draws every cloud to the
    // horizon, the tile's own included.

    /// The bytes the GPU takes (the packed arrays).
    size_t bytes() const;
    /// The heap bytes this tile holds (every array's capacity: the packed arrays and the tile's
    /// own meshes and objects).
    size_t held_bytes() const;
};

/// Packs a tile for the viewer. Thread-safe.
ViewerTile pack_viewer_tile(Tile tile);

} // namespace patchwork
