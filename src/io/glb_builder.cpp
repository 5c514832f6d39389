#include "glb_builder.hpp"

#include "patchwork/color_space.hpp"
#include "patchwork/error.hpp"
#include "patchwork/models.hpp"
#include "patchwork/scene_file.hpp"

#include <algorithm>
#include <cmath>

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
    tinygltf::Accessor a;
    a.bufferView = view(values.data(), values.size() * sizeof(float), target);
    a.componentType = kFloat;
    a.count = values.size() / static_cast<size_t>(components);
    a.type = type;
    if (minmax && a.count) {
        a.minValues.assign(components, 1e300);
        a.maxValues.assign(components, -1e300);
        for (size_t k = 0; k < values.size(); ++k) {
            a.minValues[k % components] = std::min(a.minValues[k % components], static_cast<double>(values[k]));
            a.maxValues[k % components] = std::max(a.maxValues[k % components], static_cast<double>(values[k]));
        }
    }
    m_.accessors.push_back(a);
    return static_cast<int>(m_.accessors.size() - 1);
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

int GlbBuilder::mesh(const std::string& name, std::span<const MeshPart> parts, int material) {
    std::vector<float> pos, nrm, col;
    std::vector<uint16_t> col16;
    for (const auto& [tm, offset] : parts)
        for (size_t t = 0; t < tm->triangle_count(); ++t) {
            const glm::u8vec3 k = tm->face_colors[t];
            const float r = srgb8_to_linear(k.r), g = srgb8_to_linear(k.g), b = srgb8_to_linear(k.b);  // glTF colours are linear
            const auto unorm16 = [](float v) { return static_cast<uint16_t>(std::lround(std::clamp(v, 0.0f, 1.0f) * 65535.0f)); };
            for (int c = 0; c < 3; ++c) {
                const glm::vec3& p = tm->positions[tm->indices[3 * t + c]];
                pos.insert(pos.end(), {static_cast<float>(offset.x + p.x), static_cast<float>(offset.y + p.y), static_cast<float>(offset.z + p.z)});
                if (format_.normals) {
                    const glm::vec3& n = tm->face_normals[t];
                    nrm.insert(nrm.end(), {n.x, n.y, n.z});
                }
                if (format_.unorm16_colors) col16.insert(col16.end(), {unorm16(r), unorm16(g), unorm16(b), 65535});
                else col.insert(col.end(), {r, g, b});
            }
        }
    if (pos.empty()) return -1;
    triangles_ += pos.size() / 9;
    tinygltf::Primitive prim;
    prim.mode = TINYGLTF_MODE_TRIANGLES;
    prim.material = material;
    prim.attributes["POSITION"] = accessor(pos, TINYGLTF_TYPE_VEC3, 3, true, TINYGLTF_TARGET_ARRAY_BUFFER);
    if (format_.normals) prim.attributes["NORMAL"] = accessor(nrm, TINYGLTF_TYPE_VEC3, 3, false, TINYGLTF_TARGET_ARRAY_BUFFER);
    if (format_.unorm16_colors) {
        tinygltf::Accessor a;
        a.bufferView = view(col16.data(), col16.size() * sizeof(uint16_t), TINYGLTF_TARGET_ARRAY_BUFFER);
        a.componentType = TINYGLTF_COMPONENT_TYPE_UNSIGNED_SHORT;
        a.normalized = true;
        a.count = col16.size() / 4;
        a.type = TINYGLTF_TYPE_VEC4;
        m_.accessors.push_back(a);
        prim.attributes["COLOR_0"] = static_cast<int>(m_.accessors.size() - 1);
    } else {
        prim.attributes["COLOR_0"] = accessor(col, TINYGLTF_TYPE_VEC3, 3, false, TINYGLTF_TARGET_ARRAY_BUFFER);
    }
    tinygltf::Mesh mesh;
    mesh.name = name;
    mesh.primitives.push_back(prim);
    m_.meshes.push_back(mesh);
    return static_cast<int>(m_.meshes.size() - 1);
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
    tinygltf::TinyGLTF writer;
    if (!writer.WriteGltfSceneToStream(&m_, out, false, true)) throw Error("tinygltf could not write the glTF file");
}

} // namespace patchwork::glb
