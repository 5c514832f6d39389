// One tile as binary glTF 2.0: the content of a 3D Tiles tile (patchwork serve and
// export --format 3dtiles). The same parts as scene.glb without its sun and clouds: the
// terrain (flat shaded), the water, and on level 0 one mesh per model kind (trees, sheep)
// drawn once per instance through EXT_mesh_gpu_instancing.
//
// Compact, since a server sends it many times a second: indexed meshes whose vertices are a
// float POSITION and a COLOR_0 of normalized unsigned shorts (the face's linear colour), the
// corners of same-coloured neighbouring faces welded into one vertex and everything ordered for
// the GPU's caches (meshoptimizer), and no NORMAL: glTF clients compute flat normals for a mesh
// without them (glTF 2.0 §3.7.2.1), which is the look these meshes have anyway.
//
// Frame: metres, y up (glTF's convention). Every node's translation is the tile's corner in
// world metres, (key.x·size_m, 0, key.z·size_m), held as a double in the JSON; the positions
// are floats relative to that corner, so they keep their precision at any distance from the
// world origin (DESIGN.md §2).
#pragma once

#include "patchwork/tile.hpp"

#include <cstdint>
#include <vector>

namespace patchwork {

struct TileGlbOptions {
    /// Skirts: along each border edge of the terrain, a wall hanging this far (metres) down
    /// from it, so that where a client draws neighbours of different levels side by side (3D
    /// Tiles clients draw every tile on its own and stitch nothing), the sky does not show
    /// through the crack between their borders. 0: none.
    double skirt_depth_m = 0.0;
    /// No skirt reaches below this height (metres): the bottom of the tile's bounding volume.
    double skirt_floor_m = -1e30;
};

struct TileGlbSummary {
    size_t triangles = 0;   ///< terrain, water and one copy of each model
    size_t instances = 0;   ///< trees and sheep
};

/// The GLB bytes of `tile`. Throws patchwork::Error if tinygltf fails.
std::vector<uint8_t> tile_glb(const Tile& tile, const TileGlbOptions& options = {}, TileGlbSummary* summary = nullptr);

} // namespace patchwork
