#include "scene/glb_builder.hpp"

#include "scene/glb_writer.hpp"

#include "patchwork/color_space.hpp"
#include "patchwork/error.hpp"
#include "patchwork/models.hpp"
#include "patchwork/scene_file.hpp"

#include <meshoptimizer.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <ostream>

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
    auto [index, out] = view_space(bytes, target);
    if (bytes) std::memcpy(out, data, bytes);
    return index;
}

std::pair<int, uint8_t*> GlbBuilder::view_space(size_t bytes, int target) {
    view_filters_.emplace_back();
    auto& buf = m_.buffers[0].data;
    const size_t start = (buf.size() + 3) & ~size_t{3};
    buf.resize(start + bytes, 0);
    tinygltf::BufferView v;
    v.buffer = 0;
    v.byteOffset = start;
    v.byteLength = bytes;
    v.target = target;
    m_.bufferViews.push_back(v);
    return {static_cast<int>(m_.bufferViews.size() - 1), buf.data() + start};
}

std::pair<int, uint8_t*> GlbBuilder::attribute_space(size_t count, int component_type, int type, size_t element_bytes, bool normalized,
                                                     int target) {
    auto [view_index, out] = view_space(count * element_bytes, target);
    tinygltf::Accessor a;
    a.bufferView = view_index;
    a.componentType = component_type;
    a.normalized = normalized;
    a.count = count;
    a.type = type;
    m_.accessors.push_back(a);
    return {static_cast<int>(m_.accessors.size() - 1), out};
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

// The post-transform vertex cache the FIFO ordering assumes (meshoptimizer's suggested 16).
constexpr unsigned kVertexCacheSize = 16;

// A vertex of the flat-shaded mesh: a source vertex's position and the sRGB colour of the faces
// that share it (the linear colour is looked up when written).
struct Corner {
    float position[3];
    uint8_t color[4];  // sRGB, and a pad byte: 16 bytes a vertex
};

// Welds the corners of the placed parts: corners at the same position (bit for bit, across
// parts: a skirt's top is the terrain's edge) with the same colour become one vertex, numbered
// in the order their first corner comes (triangle order). That is what
// meshopt_generateVertexRemap gives for the list of every corner, but it hashes positions once
// a source vertex (meshoptimizer again) instead of once a corner, and then finds a corner's
// colour among the few vertices already made at its position. `indices` gets three per
// triangle. Returns the vertices.
std::vector<Corner> weld(std::span<const MeshPart> parts, size_t corner_count, std::vector<unsigned>& indices) {
    constexpr uint32_t kNone = UINT32_MAX;
    // Every part's positions, placed, and each one's position id (its first equal).
    std::vector<glm::vec3> placed;
    for (const auto& [tm, offset] : parts)
        for (const glm::vec3& p : tm->positions)
            placed.emplace_back(static_cast<float>(offset.x + p.x), static_cast<float>(offset.y + p.y), static_cast<float>(offset.z + p.z));
    std::vector<unsigned> position_id(placed.size());
    meshopt_generateVertexRemap(position_id.data(), nullptr, placed.size(), placed.data(), placed.size(), sizeof(glm::vec3));
    // Per welded vertex, the next one at the same position and its colour packed, side by side:
    // the search walks this array only.
    struct Link {
        uint32_t next;
        uint32_t rgb;
    };
    std::vector<Corner> vertices;
    std::vector<Link> links;
    vertices.reserve(corner_count);
    links.reserve(corner_count);
    indices.reserve(corner_count);
    std::vector<uint32_t> first(placed.size(), kNone);  // per position id: its most recent welded vertex
    size_t base = 0;
    for (const auto& [tm, offset] : parts) {
        for (size_t t = 0; t < tm->triangle_count(); ++t) {
            const glm::u8vec3 k = tm->face_colors[t];
            const uint32_t rgb = uint32_t{k.r} | uint32_t{k.g} << 8 | uint32_t{k.b} << 16;
            for (size_t c = 0; c < 3; ++c) {
                const size_t source = base + tm->indices[3 * t + c];
                const uint32_t at = position_id[source];
                uint32_t v = first[at];
                while (v != kNone && links[v].rgb != rgb) v = links[v].next;
                if (v == kNone) {
                    v = static_cast<uint32_t>(vertices.size());
                    const glm::vec3& p = placed[source];
                    vertices.push_back({{p.x, p.y, p.z}, {k.r, k.g, k.b, 0}});
                    links.push_back({first[at], rgb});
                    first[at] = v;
                }
                indices.push_back(v);
            }
        }
        base += tm->positions.size();
    }
    return vertices;
}

uint16_t to_unorm16(float v) { return static_cast<uint16_t>(std::lround(std::clamp(v, 0.0f, 1.0f) * 65535.0f)); }

// The linear value of each 8-bit sRGB channel, as a float and as a normalized unsigned short or
// byte.
const std::array<float, 256>& linear_table() {
    static const std::array<float, 256> t = [] {
        std::array<float, 256> out{};
        for (int c = 0; c < 256; ++c) out[static_cast<size_t>(c)] = srgb8_to_linear(static_cast<uint8_t>(c));
        return out;
    }();
    return t;
}
const std::array<uint8_t, 256>& unorm8_table() {
    static const std::array<uint8_t, 256> t = [] {
        std::array<uint8_t, 256> out{};
        for (size_t c = 0; c < 256; ++c) out[c] = static_cast<uint8_t>(std::lround(std::clamp(linear_table()[c], 0.0f, 1.0f) * 255.0f));
        return out;
    }();
    return t;
}
const std::array<uint16_t, 256>& unorm16_table() {
    static const std::array<uint16_t, 256> t = [] {
        std::array<uint16_t, 256> out{};
        for (size_t c = 0; c < 256; ++c) out[c] = to_unorm16(linear_table()[c]);
        return out;
    }();
    return t;
}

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

int GlbBuilder::build_mesh(const std::string& name, std::span<const MeshPart> parts, int material, Dequantization* dequantize,
                           const PositionGrid* grid) {
    size_t corner_count = 0;
    for (const auto& part : parts) corner_count += 3 * part.first->triangle_count();
    if (corner_count == 0) return -1;
    triangles_ += corner_count / 3;

    // Same-coloured corners of a vertex welded (weld above), then meshoptimizer orders the
    // triangles for the post-transform vertex cache and the vertices for fetch locality. All
    // deterministic: the same tile gives the same bytes. The cache order is meshoptimizer's
    // FIFO variant: a tile served on request is made in the request's time, and the full
    // optimizer took two fifths of it, for low-poly meshes whose draw cost is small.
    std::vector<unsigned> indices;
    std::vector<Corner> vertices = weld(parts, corner_count, indices);
    const size_t index_count = indices.size(), vertex_count = vertices.size();
    meshopt_optimizeVertexCacheFifo(indices.data(), indices.data(), index_count, vertex_count, kVertexCacheSize);
    meshopt_optimizeVertexFetch(vertices.data(), indices.data(), index_count, vertices.data(), vertex_count, sizeof(Corner));

    tinygltf::Primitive prim;
    prim.mode = TINYGLTF_MODE_TRIANGLES;
    prim.material = material;
    if (dequantize) {
        // KHR_mesh_quantization: unsigned shorts on the grid, or over the mesh's box; the
        // node's translation and scale map them back to metres.
        if (grid) {
            dequantize->translation = grid->origin;
            dequantize->scale = grid->step;
        } else {
            glm::dvec3 lo(1e300), hi(-1e300);
            for (const Corner& v : vertices)
                for (int c = 0; c < 3; ++c) lo[c] = std::min(lo[c], double(v.position[c])), hi[c] = std::max(hi[c], double(v.position[c]));
            for (int c = 0; c < 3; ++c) {
                dequantize->translation[c] = lo[c];
                dequantize->scale[c] = hi[c] > lo[c] ? (hi[c] - lo[c]) / 65535.0 : 1.0;  // a flat axis (water) keeps scale 1
            }
        }
        auto [index, out] = attribute_space(vertex_count, TINYGLTF_COMPONENT_TYPE_UNSIGNED_SHORT, TINYGLTF_TYPE_VEC3, 8, false);
        m_.bufferViews.back().byteStride = 8;  // three shorts padded to 8 bytes: attributes are 4-byte aligned
        std::vector<double> qmin(3, 65535.0), qmax(3, 0.0);
        for (size_t v = 0; v < vertex_count; ++v) {
            uint16_t q[4] = {0, 0, 0, 0};
            for (int c = 0; c < 3; ++c) {
                const double t = std::round((vertices[v].position[c] - dequantize->translation[c]) / dequantize->scale[c]);
                if (grid && !(t >= 0.0 && t <= 65535.0))
                    throw Error("mesh '" + name + "': a position lies off its quantization grid (" + std::to_string(vertices[v].position[c]) +
                                " m on axis " + std::to_string(c) + ")");
                q[c] = static_cast<uint16_t>(std::clamp(t, 0.0, 65535.0));
                qmin[c] = std::min(qmin[c], double(q[c])), qmax[c] = std::max(qmax[c], double(q[c]));
            }
            std::memcpy(out + 8 * v, q, 8);
        }
        m_.accessors[static_cast<size_t>(index)].minValues = qmin;
        m_.accessors[static_cast<size_t>(index)].maxValues = qmax;
        prim.attributes["POSITION"] = index;
        quantized_ = true;
    } else {
        // Written straight into the buffer, the box on the way. With meshopt, through its
        // exponential filter (14 mantissa bits: a tenth of a millimetre on a model's metres),
        // and the box of what the client decodes.
        auto [index, out] = attribute_space(vertex_count, kFloat, TINYGLTF_TYPE_VEC3, 12, false);
        std::vector<float> decoded(3 * vertex_count);
        for (size_t v = 0; v < vertex_count; ++v) std::memcpy(&decoded[3 * v], vertices[v].position, 12);
        if (format_.meshopt) {
            meshopt_encodeFilterExp(out, vertex_count, 12, 14, decoded.data());
            std::memcpy(decoded.data(), out, 12 * vertex_count);
            meshopt_decodeFilterExp(decoded.data(), vertex_count, 12);
            view_filters_[static_cast<size_t>(m_.accessors[static_cast<size_t>(index)].bufferView)] = "EXPONENTIAL";
        } else {
            std::memcpy(out, decoded.data(), 12 * vertex_count);
        }
        std::vector<double> lo(3, 1e300), hi(3, -1e300);
        for (size_t k = 0; k < decoded.size(); ++k) lo[k % 3] = std::min(lo[k % 3], double(decoded[k])), hi[k % 3] = std::max(hi[k % 3], double(decoded[k]));
        m_.accessors[static_cast<size_t>(index)].minValues = lo;
        m_.accessors[static_cast<size_t>(index)].maxValues = hi;
        prim.attributes["POSITION"] = index;
    }
    const std::array<float, 256>& linear = linear_table();
    if (format_.meshopt) {
        // Normalized bytes: what a meshopt client gets (gltfpack's default too); a linear
        // step of 1/255 is under one sRGB step for these colours' mid tones.
        const std::array<uint8_t, 256>& unorm = unorm8_table();
        auto [index, out] = attribute_space(vertex_count, TINYGLTF_COMPONENT_TYPE_UNSIGNED_BYTE, TINYGLTF_TYPE_VEC4, 4, true);
        for (size_t v = 0; v < vertex_count; ++v) {
            const uint8_t rgba[4] = {unorm[vertices[v].color[0]], unorm[vertices[v].color[1]], unorm[vertices[v].color[2]], 255};
            std::memcpy(out + 4 * v, rgba, 4);
        }
        prim.attributes["COLOR_0"] = index;
    } else if (format_.unorm16_colors || format_.quantize) {
        const std::array<uint16_t, 256>& unorm = unorm16_table();
        auto [index, out] = attribute_space(vertex_count, TINYGLTF_COMPONENT_TYPE_UNSIGNED_SHORT, TINYGLTF_TYPE_VEC4, 8, true);
        for (size_t v = 0; v < vertex_count; ++v) {
            const uint16_t rgba[4] = {unorm[vertices[v].color[0]], unorm[vertices[v].color[1]], unorm[vertices[v].color[2]], 65535};
            std::memcpy(out + 8 * v, rgba, 8);
        }
        prim.attributes["COLOR_0"] = index;
    } else {
        auto [index, out] = attribute_space(vertex_count, kFloat, TINYGLTF_TYPE_VEC3, 12, false);
        for (size_t v = 0; v < vertex_count; ++v) {
            const float rgb[3] = {linear[vertices[v].color[0]], linear[vertices[v].color[1]], linear[vertices[v].color[2]]};
            std::memcpy(out + 12 * v, rgb, 12);
        }
        prim.attributes["COLOR_0"] = index;
    }

    // Indices: unsigned shorts while the vertices fit.
    tinygltf::Accessor ia;
    if (vertex_count <= 65535) {
        auto [view_index, out] = view_space(index_count * sizeof(uint16_t), TINYGLTF_TARGET_ELEMENT_ARRAY_BUFFER);
        for (size_t k = 0; k < index_count; ++k) {
            const uint16_t i = static_cast<uint16_t>(indices[k]);
            std::memcpy(out + 2 * k, &i, 2);
        }
        ia.bufferView = view_index;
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
    return build_mesh(name, parts, material, nullptr, nullptr);
}

int GlbBuilder::mesh_node(const std::string& name, std::span<const MeshPart> parts, int material, const PositionGrid* grid) {
    Dequantization dq;
    tinygltf::Node n;
    n.name = name;
    n.mesh = build_mesh(name, parts, material, grid || format_.quantize ? &dq : nullptr, grid);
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
    if (format_.meshopt) {
        // meshoptimizer's filters before its codec: translations and scales as floats with
        // 16 and 12 mantissa bits (4 mm within a 256 m tile; a scale to 0.03%), rotations as
        // 12-bit quaternions (under 0.05°), decoded by the client to floats and normalized shorts.
        const size_t n = instances.count();
        const auto exponential = [&](const std::vector<float>& values, int bits) {
            auto [index, out] = attribute_space(n, kFloat, TINYGLTF_TYPE_VEC3, 12, false, 0);
            meshopt_encodeFilterExp(out, n, 12, bits, values.data());
            view_filters_[static_cast<size_t>(m_.accessors[static_cast<size_t>(index)].bufferView)] = "EXPONENTIAL";
            return index;
        };
        attributes["TRANSLATION"] = tinygltf::Value(exponential(instances.translations, 16));
        auto [rotation, out] = attribute_space(n, TINYGLTF_COMPONENT_TYPE_SHORT, TINYGLTF_TYPE_VEC4, 8, true, 0);
        meshopt_encodeFilterQuat(out, n, 8, 12, instances.rotations.data());
        view_filters_[static_cast<size_t>(m_.accessors[static_cast<size_t>(rotation)].bufferView)] = "QUATERNION";
        attributes["ROTATION"] = tinygltf::Value(rotation);
        attributes["SCALE"] = tinygltf::Value(exponential(instances.scales, 12));
    } else {
        attributes["TRANSLATION"] = tinygltf::Value(accessor(instances.translations, TINYGLTF_TYPE_VEC3, 3, false, 0));
        attributes["ROTATION"] = tinygltf::Value(accessor(instances.rotations, TINYGLTF_TYPE_VEC4, 4, false, 0));
        attributes["SCALE"] = tinygltf::Value(accessor(instances.scales, TINYGLTF_TYPE_VEC3, 3, false, 0));
    }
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

std::vector<uint8_t> GlbBuilder::bytes() {
    if (quantized_) {
        // Quantized attributes mean something else to a reader without the extension.
        for (auto* list : {&m_.extensionsUsed, &m_.extensionsRequired})
            if (std::find(list->begin(), list->end(), "KHR_mesh_quantization") == list->end()) list->push_back("KHR_mesh_quantization");
    }
    return write_glb(m_, format_.meshopt, view_filters_);
}

void GlbBuilder::write(std::ostream& out) {
    const std::vector<uint8_t> b = bytes();
    out.write(reinterpret_cast<const char*>(b.data()), static_cast<std::streamsize>(b.size()));
}

} // namespace patchwork::glb
