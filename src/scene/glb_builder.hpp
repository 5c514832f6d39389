// GlbBuilder: the binary-glTF assembly shared by scene.glb (gltf_scene.cpp) and the 3D Tiles
// tile content (tile_glb.cpp). Internal to patchwork_io: it includes tinygltf, which no public
// header does.
#pragma once

#include "patchwork/instances.hpp"
#include "patchwork/tile_mesh.hpp"

#include <tiny_gltf.h>

#include <glm/vec3.hpp>

#include <ostream>
#include <span>
#include <string>
#include <utility>
#include <vector>

namespace patchwork::glb {

/// One placed part of a mesh: a TileMesh and the offset (metres) added to its positions.
using MeshPart = std::pair<const TileMesh*, glm::dvec3>;

/// Per-instance transforms of one model kind, as EXT_mesh_gpu_instancing wants them.
struct InstanceArrays {
    std::vector<float> translations;  ///< xyz per instance, metres
    std::vector<float> rotations;     ///< unit quaternion xyzw per instance
    std::vector<float> scales;        ///< xyz per instance
    size_t count() const { return translations.size() / 3; }
    /// Appends instance `i` placed at `offset` + its position.
    void add(const Instance& i, const glm::dvec3& offset);
};

/// What each vertex of a flat-shaded mesh carries: POSITION and COLOR_0, never NORMAL. glTF
/// clients must compute flat normals for a mesh without them (glTF 2.0 §3.7.2.1), which is
/// these meshes' look, and without per-face normals the corners of same-coloured neighbouring
/// faces are one vertex (measured on a 64-tile scene.glb: 13.9 MB with normals and no index,
/// 14.4 MB with normals indexed, 6.9 MB without normals indexed).
struct VertexFormat {
    /// COLOR_0 as normalized unsigned shorts (VEC4, alpha 1) instead of float VEC3: 8 bytes
    /// instead of 12, and still finer than the 8-bit sRGB colours it comes from.
    bool unorm16_colors = false;
    /// KHR_mesh_quantization (listed as required): COLOR_0 as normalized unsigned shorts, and
    /// the POSITIONs of meshes drawn through mesh_node() as
    /// unsigned shorts over the mesh's box, which the node's translation and scale map back to
    /// metres (a step of 1/65535 of the box per axis; lossy). Other meshes keep float positions:
    /// an instanced mesh's dequantization would have to be folded into every instance.
    bool quantize = false;
    /// EXT_meshopt_compression (listed as required): every buffer view stored as
    /// meshoptimizer's codecs encode it (glb_writer.hpp); COLOR_0 as normalized bytes (linear,
    /// to 1/255); instance transforms through meshoptimizer's filters (instanced_node).
    bool meshopt = false;
};

/// Positions on a fixed grid instead of floats (KHR_mesh_quantization): per axis, the unsigned
/// short q = round((p − origin) / step) of a position p (metres, relative to the mesh's node),
/// which the node maps back with translation origin and scale step. Two meshes on one grid
/// give a position they share the same q: a tile's grid is anchored at its corner, with one
/// step per level, so neighbours' border vertices decode to the same place.
struct PositionGrid {
    glm::dvec3 origin{0.0};
    glm::dvec3 step{1.0};
};

/// The node transform that maps a quantized mesh's positions back to metres.
struct Dequantization {
    glm::dvec3 translation{0.0};
    glm::dvec3 scale{1.0};
};

class GlbBuilder {
public:
    explicit GlbBuilder(VertexFormat format = {});

    /// Appends a 4-byte aligned block and a bufferView over it; returns the view's index.
    int view(const void* data, size_t bytes, int target);
    /// A float accessor over `values` (`components` per element), with min/max when asked.
    int accessor(const std::vector<float>& values, int type, int components, bool minmax, int target);
    int material(const std::string& name, double roughness);
    /// A flat-shaded, indexed mesh from placed TileMeshes: each corner carries its face's linear
    /// colour (see VertexFormat); the same-coloured corners of a vertex are one vertex, and the
    /// triangles and vertices are ordered for the GPU's caches (meshoptimizer). Positions stay floats. Returns -1
    /// when there is no triangle.
    int mesh(const std::string& name, std::span<const MeshPart> parts, int material);
    /// mesh() and the one node that draws it. With `grid` its positions are on that grid; else,
    /// with VertexFormat::quantize, on one spanning the mesh's box; the node carries the
    /// dequantization either way. Returns the node's index, or -1 when there is no triangle.
    /// Throws patchwork::Error when a position lies off the grid's 65,536 steps.
    int mesh_node(const std::string& name, std::span<const MeshPart> parts, int material, const PositionGrid* grid = nullptr);
    int node(tinygltf::Node n);
    /// A node drawing model `kind` once per instance through EXT_mesh_gpu_instancing, or -1
    /// when there are none. `material` is the material of the model's mesh.
    int instanced_node(ModelKind kind, const InstanceArrays& instances, int material);
    /// One node per instance, all drawing one mesh of model `kind` (for clients without
    /// EXT_mesh_gpu_instancing); empty when there are none.
    std::vector<int> instance_nodes(ModelKind kind, const InstanceArrays& instances, int material);

    tinygltf::Model& model() { return m_; }
    size_t triangles() const { return triangles_; }
    /// The model as GLB bytes (glb_writer.hpp), meshopt-compressed with VertexFormat::meshopt.
    std::vector<uint8_t> bytes();
    /// The same, written to `out`.
    void write(std::ostream& out);

private:
    int build_mesh(const std::string& name, std::span<const MeshPart> parts, int material, Dequantization* dequantize,
                   const PositionGrid* grid);
    /// A 4-byte aligned block of `bytes` (zeros) and a bufferView over it: the view's index and
    /// where to write the block, valid until the buffer next grows.
    std::pair<int, uint8_t*> view_space(size_t bytes, int target);
    /// An accessor over `count` tightly packed elements in a block of its own (view_space): its
    /// index and where to write the elements.
    std::pair<int, uint8_t*> attribute_space(size_t count, int component_type, int type, size_t element_bytes, bool normalized,
                                             int target = TINYGLTF_TARGET_ARRAY_BUFFER);
    /// An accessor over `count` elements of `element_bytes` each, `stride` bytes apart, in a
    /// bufferView of its own for `target` (0: none, as instance transforms have).
    int attribute(const void* data, size_t count, int component_type, int type, size_t element_bytes, size_t stride,
                  bool normalized, int target = TINYGLTF_TARGET_ARRAY_BUFFER);

    VertexFormat format_;
    tinygltf::Model m_;
    size_t triangles_ = 0;
    bool quantized_ = false;  // some positions are quantized: KHR_mesh_quantization is required
    std::vector<std::string> view_filters_;  // per buffer view: its meshopt filter ("" for none)
};

} // namespace patchwork::glb
