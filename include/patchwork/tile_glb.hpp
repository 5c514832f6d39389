// One tile as binary glTF 2.0: the content of a 3D Tiles tile (patchwork serve and
// export --format 3dtiles). The same parts as scene.glb without its sun and clouds: the
// terrain (flat shaded), the water, and on level 0 one mesh per model kind (trees, sheep)
// drawn once per instance through EXT_mesh_gpu_instancing.
//
// Compact, since a server sends it many times a second: indexed meshes whose vertices are a
// POSITION and a COLOR_0 of normalized unsigned shorts (the face's linear colour), the corners
// of same-coloured neighbouring faces welded into one vertex and everything ordered for the
// GPU's caches (meshoptimizer), and no NORMAL: glTF clients compute flat normals for a mesh
// without them (glTF 2.0 §3.7.2.1), which is the look these meshes have anyway. With
// TileCompression::Meshopt (what serve and the 3D Tiles export send) the terrain's and water's
// positions are unsigned shorts on the tile's grid (KHR_mesh_quantization) and every buffer is
// meshopt-compressed (EXT_meshopt_compression), both required; with None, float positions and
// nothing compressed, for clients without a meshopt decoder.
//
// The grid: x and z in steps of size_m / 32768 from the tile's corner, y in the smallest
// power-of-two multiple of that step that spans the world's heights (height_min_m ..
// height_max_m) in 65,536 steps, from a multiple of that step. It depends on the level and the
// world only, so the border vertices two neighbours share decode to the same position, bit for
// bit; a position moves by at most half a step (4 mm on a 256 m level-0 tile).
//
// Frame: metres, y up (glTF's convention). Every node's translation is the tile's corner in
// world metres, (key.x·size_m, 0, key.z·size_m), plus a quantized mesh's grid origin, held as a
// double in the JSON; the positions are relative to it, so they keep their precision at any
// distance from the world origin (DESIGN.md §2).
#pragma once

#include "patchwork/tile.hpp"

#include <cstdint>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

namespace patchwork {

/// How a tile's GLB stores its meshes (see the header comment).
enum class TileCompression { None, Meshopt };
/// "none", "meshopt".
std::string_view to_string(TileCompression c);
/// The compression named `name`, or nullopt.
std::optional<TileCompression> parse_tile_compression(std::string_view name);
/// The name of the bytes tile_glb writes with compression `c` in this version of the encoding
/// ("meshopt4"): the last part of a tile's URL and a cache's content rows.
std::string encoding_name(TileCompression c);

/// The version of the GLB encoding, in every tile URL (implicit_tileset.hpp): bump it when the
/// same tile and options give other bytes (1: unindexed; 2: indexed and welded; 3: triangles in
/// FIFO vertex-cache order; 4: the JSON written by Patchwork, meshopt compression).
inline constexpr uint32_t kTileGlbEncoding = 4;

struct TileGlbOptions {
    /// Skirts: along each border edge of the terrain, a wall hanging this far (metres) down
    /// from it, so that where a client draws neighbours of different levels side by side (3D
    /// Tiles clients draw every tile on its own and stitch nothing), the sky does not show
    /// through the crack between their borders. 0: none.
    double skirt_depth_m = 0.0;
    /// No skirt reaches below this height (metres): the bottom of the tile's bounding volume.
    double skirt_floor_m = -1e30;
    TileCompression compression = TileCompression::None;
    /// The world's heights, metres, everything the meshes hold included (skirts down to
    /// skirt_floor_m): the quantization grid's range. Needed for Meshopt.
    double height_min_m = 0.0;
    double height_max_m = 0.0;
};

struct TileGlbSummary {
    size_t triangles = 0;   ///< terrain, water and one copy of each model
    size_t instances = 0;   ///< trees and sheep
};

/// The GLB bytes of `tile`. Throws patchwork::Error if tinygltf fails.
std::vector<uint8_t> tile_glb(const Tile& tile, const TileGlbOptions& options = {}, TileGlbSummary* summary = nullptr);

} // namespace patchwork
