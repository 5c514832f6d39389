// A region as one binary glTF 2.0 file (scene.glb), written with tinygltf: the terrain with
// flat-shaded per-triangle colours (COLOR_0), the water, one mesh per model kind drawn once per
// instance (through EXT_mesh_gpu_instancing, or by one node per instance), one node per cloud (each cloud its own mesh), and
// the sun as a KHR_lights_punctual directional light. Positions are metres relative to the
// region's minimum corner, y up (glTF's convention too).
#pragma once

#include "patchwork/region.hpp"
#include "patchwork/tile.hpp"
#include "patchwork/tile_glb.hpp"
#include "patchwork/tile_mesh.hpp"

#include <cstdint>
#include <functional>
#include <ostream>
#include <span>

namespace patchwork {

struct GltfSummary {
    size_t meshes = 0;
    size_t nodes = 0;
    size_t instances = 0;
    size_t triangles = 0;
};

/// How the trees and sheep are written.
enum class GltfInstancing {
    /// One node per model kind drawing every instance through EXT_mesh_gpu_instancing: compact,
    /// read by three.js, CesiumJS and Babylon.js; clients without it (Blender 3.4's importer)
    /// silently draw one copy at the origin, or none.
    Gpu,
    /// One node per instance, all sharing their kind's mesh: plain glTF 2.0, read by every client.
    Nodes,
};

/// The mesh of cloud shape `variant` (metres, centred on the origin): make_cloud of
/// patchwork/cloud_model.hpp (patchwork::clouds, OpenVDB), or any other maker of cloud meshes.
using CloudMeshFn = std::function<TileMesh(uint32_t variant)>;

/// Writes the tiles of `region` to `out` as GLB: indexed meshes, welded and ordered for the
/// GPU's caches (meshoptimizer). With `quantize`, KHR_mesh_quantization (required): the terrain's
/// and water's positions as unsigned shorts over their box (a step of 1/65535 of it per axis),
/// colours as unsigned shorts. With TileCompression::Meshopt every buffer is meshopt-compressed
/// (EXT_meshopt_compression, required; Blender cannot read it). Each cloud gets the mesh
/// `cloud_mesh` makes for its variant; without `cloud_mesh` the clouds are left out.
GltfSummary write_scene_glb(std::ostream& out, std::span<const Tile> tiles, const TileRegion& region,
                            GltfInstancing instancing = GltfInstancing::Gpu, bool quantize = false,
                            const CloudMeshFn& cloud_mesh = {}, TileCompression compression = TileCompression::None);

} // namespace patchwork
