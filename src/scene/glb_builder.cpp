#include "scene/glb_builder.hpp"

#include "patchwork/color_space.hpp"
#include "patchwork/error.hpp"
#include "patchwork/models.hpp"
#include "patchwork/scene_file.hpp"

#include <meshoptimizer.h>

#include <algorithm>
#include <cmath>
#include <cstdint>

namespace patchwork::glb {

namespace {

constexpr int kFloat = TINYGLTF_COMPONENT_TYPE_FLOAT;

} // namespace

void InstanceArrays::add(const Instance& i, const glm::dvec3& offset) {
    const glm::dvec3 p = offset + glm::dvec3(i.position);
    const glm::quat q = instance_rotation(i);
    translations.insert(translations.end(), {static_cast<float>(p.x), static_cast<float>(p.y), static_cast<float>(p.z)});
    rotations.insert(rotations.end(), {q.x, q.y, q.z, q.w});
    scales.insert(scales.end(), {i.scale, i.scale, i.scale});
}

GlbBuilder::GlbBuilder(VertexFormat format) : format_(format) {
    m_.buffers.emplace_back();
    m_.asset.version = "2.0";
    m_.asset.generator = "Patchwork";
}

int GlbBuilder::view(const void* data, size_t bytes, int target) {
    auto& buf = m_.buffers[0].data;
    while (buf.size() % 4) buf.push_back(0);
    tinygltf::BufferView v;
    v.buffer = 0;
    v.byteOffset = buf.size();
    v.byteLength = bytes;
    v.target = target;
    buf.insert(buf.end(), static_cast<const unsigned char*>(data), static_cast<const unsigned char*>(data) + bytes);
    m_.bufferViews.push_back(v);
    return static_cast<int>(m_.bufferViews.size() - 1);
}

int GlbBuilder::accessor(const std::vector<float>& values, int type, int components, bool minmax, int target) {
    const size_t element = sizeof(float) * static_cast<size_t>(components);
    const int index = attribute(values.data(), values.size() / static_cast<size_t>(components), kFloat, type, element, element,
                                false, target);
    tinygltf::Accessor& a = m_.accessors[static_cast<size_t>(index)];
    if (minmax && a.count) {
        a.minValues.assign(components, 1e300);
        a.maxValues.assign(components, -1e300);
        for (size_t k = 0; k < values.size(); ++k) {
            a.minValues[k % components] = std::min(a.minValues[k % components], static_cast<double>(values[k]));
            a.maxValues[k % components] = std::max(a.maxValues[k % components], static_cast<double>(values[k]));
        }
    }
    return index;
}

int GlbBuilder::material(const std::string& name, double roughness) {
    tinygltf::Material mat;
    mat.name = name;
    mat.pbrMetallicRoughness.metallicFactor = 0.0;
    mat.pbrMetallicRoughness.roughnessFactor = roughness;
    mat.doubleSided = false;
    m_.materials.push_back(mat);
    return static_cast<int>(m_.materials.size() - 1);
}

namespace {

// One corner of a flat-shaded triangle, as the key meshoptimizer welds identical corners by
// (bytes compared: only corners with the same position and colour are shared).
struct Corner {
    float position[3];
    float color[3];  // linear
};

uint16_t to_unorm16(float v) { return static_cast<uint16_t>(std::lround(std::clamp(v, 0.0f, 1.0f) * 65535.0f)); }

} // namespace

int GlbBuilder::attribute(const void* data, size_t count, int component_type, int type, size_t element_bytes,
                          size_t stride, bool normalized, int target) {
    tinygltf::Accessor a;
    a.bufferView = view(data, count * stride, target);
    if (stride != element_bytes) m_.bufferViews[static_cast<size_t>(a.bufferView)].byteStride = stride;
    a.componentType = component_type;
    a.normalized = normalized;
    a.count = count;
    a.type = type;
    m_.accessors.push_back(a);
    return static_cast<int>(m_.accessors.size() - 1);
}

int GlbBuilder::build_mesh(const std::string& name, std::span<const MeshPart> parts, int material, Dequantization* dequantize) {
    // Three corners per triangle, each with its face's colour.
    std::vector<Corner> corners;
    for (const auto& [tm, offset] : parts)
        for (size_t t = 0; t < tm->triangle_count(); ++t) {
            const glm::u8vec3 k = tm->face_colors[t];
            for (int c = 0; c < 3; ++c) {
                const glm::vec3& p = tm->positions[tm->indices[3 * t + c]];
                corners.push_back({{static_cast<float>(offset.x + p.x), static_cast<float>(offset.y + p.y), static_cast<float>(offset.z + p.z)},
                                   {srgb8_to_linear(k.r), srgb8_to_linear(k.g), srgb8_to_linear(k.b)}});  // glTF colours are linear
            }
        }
    if (corners.empty()) return -1;
    triangles_ += corners.size() / 3;

    // meshoptimizer: weld identical corners (every corner a same-coloured neighbour shares),
    // then order the triangles for the post-transform vertex cache and the vertices for fetch
    // locality. All deterministic: the same tile gives the same bytes.
    const size_t index_count = corners.size();
    std::vector<unsigned int> remap(index_count);
    const size_t vertex_count = meshopt_generateVertexRemap(remap.data(), nullptr, index_count, corners.data(), index_count, sizeof(Corner));
    std::vector<Corner> vertices(vertex_count);
    meshopt_remapVertexBuffer(vertices.data(), corners.data(), index_count, sizeof(Corner), remap.data());
    std::vector<unsigned int> indices(index_count);
    meshopt_remapIndexBuffer(indices.data(), nullptr, index_count, remap.data());
    meshopt_optimizeVertexCache(indices.data(), indices.data(), index_count, vertex_count);
    meshopt_optimizeVertexFetch(vertices.data(), indices.data(), index_count, vertices.data(), vertex_count, sizeof(Corner));

    tinygltf::Primitive prim;
    prim.mode = TINYGLTF_MODE_TRIANGLES;
    prim.material = material;
    if (dequantize) {
        // KHR_mesh_quantization: unsigned shorts over the mesh's box, which the node's
        // translation and scale map back to metres.
        glm::dvec3 lo(1e300), hi(-1e300);
        for (const Corner& v : vertices)
            for (int c = 0; c < 3; ++c) lo[c] = std::min(lo[c], double(v.position[c])), hi[c] = std::max(hi[c], double(v.position[c]));
        for (int c = 0; c < 3; ++c) {
            dequantize->translation[c] = lo[c];
            dequantize->scale[c] = hi[c] > lo[c] ? (hi[c] - lo[c]) / 65535.0 : 1.0;  // a flat axis (water) keeps scale 1
        }
        std::vector<uint16_t> q(4 * vertex_count, 0);  // padded to 8 bytes: attributes are 4-byte aligned
        std::vector<double> qmin(3, 65535.0), qmax(3, 0.0);
        for (size_t v = 0; v < vertex_count; ++v)
            for (int c = 0; c < 3; ++c) {
                const double t = (vertices[v].position[c] - dequantize->translation[c]) / dequantize->scale[c];
                q[4 * v + c] = static_cast<uint16_t>(std::lround(std::clamp(t, 0.0, 65535.0)));
                qmin[c] = std::min(qmin[c], double(q[4 * v + c])), qmax[c] = std::max(qmax[c], double(q[4 * v + c]));
            }
        prim.attributes["POSITION"] = attribute(q.data(), vertex_count, TINYGLTF_COMPONENT_TYPE_UNSIGNED_SHORT, TINYGLTF_TYPE_VEC3, 6, 8, false);
        m_.accessors.back().minValues = qmin;
        m_.accessors.back().maxValues = qmax;
    } else {
        std::vector<float> pos;
        pos.reserve(3 * vertex_count);
        for (const Corner& v : vertices) pos.insert(pos.end(), v.position, v.position + 3);
        prim.attributes["POSITION"] = accessor(pos, TINYGLTF_TYPE_VEC3, 3, true, TINYGLTF_TARGET_ARRAY_BUFFER);
    }
    if (format_.unorm16_colors || format_.quantize) {
        std::vector<uint16_t> col(4 * vertex_count);
        for (size_t v = 0; v < vertex_count; ++v) {
            for (int c = 0; c < 3; ++c) col[4 * v + c] = to_unorm16(vertices[v].color[c]);
            col[4 * v + 3] = 65535;
        }
        prim.attributes["COLOR_0"] = attribute(col.data(), vertex_count, TINYGLTF_COMPONENT_TYPE_UNSIGNED_SHORT, TINYGLTF_TYPE_VEC4, 8, 8, true);
    } else {
        std::vector<float> col;
        col.reserve(3 * vertex_count);
        for (const Corner& v : vertices) col.insert(col.end(), v.color, v.color + 3);
        prim.attributes["COLOR_0"] = accessor(col, TINYGLTF_TYPE_VEC3, 3, false, TINYGLTF_TARGET_ARRAY_BUFFER);
    }

    // Indices: unsigned shorts while the vertices fit.
    tinygltf::Accessor ia;
    if (vertex_count <= 65535) {
        const std::vector<uint16_t> small(indices.begin(), indices.end());
        ia.bufferView = view(small.data(), small.size() * sizeof(uint16_t), TINYGLTF_TARGET_ELEMENT_ARRAY_BUFFER);
        ia.componentType = TINYGLTF_COMPONENT_TYPE_UNSIGNED_SHORT;
    } else {
        ia.bufferView = view(indices.data(), indices.size() * sizeof(unsigned int), TINYGLTF_TARGET_ELEMENT_ARRAY_BUFFER);
        ia.componentType = TINYGLTF_COMPONENT_TYPE_UNSIGNED_INT;
    }
    ia.count = index_count;
    ia.type = TINYGLTF_TYPE_SCALAR;
    m_.accessors.push_back(ia);
    prim.indices = static_cast<int>(m_.accessors.size() - 1);

    tinygltf::Mesh mesh;
    mesh.name = name;
    mesh.primitives.push_back(prim);
    m_.meshes.push_back(mesh);
    return static_cast<int>(m_.meshes.size() - 1);
}

int GlbBuilder::mesh(const std::string& name, std::span<const MeshPart> parts, int material) {
    return build_mesh(name, parts, material, nullptr);
}

int GlbBuilder::mesh_node(const std::string& name, std::span<const MeshPart> parts, int material) {
    Dequantization dq;
    tinygltf::Node n;
    n.name = name;
    n.mesh = build_mesh(name, parts, material, format_.quantize ? &dq : nullptr);
    if (n.mesh < 0) return -1;
    if (dq.translation != glm::dvec3(0.0)) n.translation = {dq.translation.x, dq.translation.y, dq.translation.z};
    if (dq.scale != glm::dvec3(1.0)) n.scale = {dq.scale.x, dq.scale.y, dq.scale.z};
    return node(std::move(n));
}

int GlbBuilder::node(tinygltf::Node n) {
    m_.nodes.push_back(std::move(n));
    return static_cast<int>(m_.nodes.size() - 1);
}

int GlbBuilder::instanced_node(ModelKind kind, const InstanceArrays& instances, int material) {
    if (instances.count() == 0) return -1;
    const TileMesh model = make_model(kind);
    const MeshPart part{&model, glm::dvec3(0.0)};
    tinygltf::Node n;
    n.name = model_name(kind);
    n.mesh = mesh(model_name(kind), {&part, 1}, material);
    tinygltf::Value::Object attributes;
    attributes["TRANSLATION"] = tinygltf::Value(accessor(instances.translations, TINYGLTF_TYPE_VEC3, 3, false, 0));
    attributes["ROTATION"] = tinygltf::Value(accessor(instances.rotations, TINYGLTF_TYPE_VEC4, 4, false, 0));
    attributes["SCALE"] = tinygltf::Value(accessor(instances.scales, TINYGLTF_TYPE_VEC3, 3, false, 0));
    tinygltf::Value::Object ext;
    ext["attributes"] = tinygltf::Value(attributes);
    n.extensions["EXT_mesh_gpu_instancing"] = tinygltf::Value(ext);
    return node(std::move(n));
}

std::vector<int> GlbBuilder::instance_nodes(ModelKind kind, const InstanceArrays& instances, int material) {
    std::vector<int> out;
    if (instances.count() == 0) return out;
    const TileMesh model = make_model(kind);
    const MeshPart part{&model, glm::dvec3(0.0)};
    const int shared = mesh(model_name(kind), {&part, 1}, material);
    for (size_t i = 0; i < instances.count(); ++i) {
        tinygltf::Node n;
        n.name = std::string(model_name(kind)) + "_" + std::to_string(i);
        n.mesh = shared;
        const float* t = &instances.translations[3 * i];
        const float* r = &instances.rotations[4 * i];
        const float* s = &instances.scales[3 * i];
        n.translation = {t[0], t[1], t[2]};
        n.rotation = {r[0], r[1], r[2], r[3]};
        n.scale = {s[0], s[1], s[2]};
        out.push_back(node(std::move(n)));
    }
    return out;
}

void GlbBuilder::write(std::ostream& out) {
    if (format_.quantize) {
        // Quantized attributes mean something else to a reader without the extension.
        for (auto* list : {&m_.extensionsUsed, &m_.extensionsRequired})
            if (std::find(list->begin(), list->end(), "KHR_mesh_quantization") == list->end()) list->push_back("KHR_mesh_quantization");
    }
    tinygltf::TinyGLTF writer;
    if (!writer.WriteGltfSceneToStream(&m_, out, false, true)) throw Error("tinygltf could not write the glTF file");
}

} // namespace patchwork::glb
