#include "scene/glb_writer.hpp"

#include "patchwork/error.hpp"

#include <meshoptimizer.h>
#include <nlohmann/json.hpp>

#include <algorithm>
#include <cstring>
#include <string>

namespace patchwork::glb {

namespace {

using json = nlohmann::ordered_json;

json to_json(const tinygltf::Value& v) {
    switch (v.Type()) {
    case tinygltf::INT_TYPE: return v.Get<int>();
    case tinygltf::REAL_TYPE: return v.Get<double>();
    case tinygltf::BOOL_TYPE: return v.Get<bool>();
    case tinygltf::STRING_TYPE: return v.Get<std::string>();
    case tinygltf::ARRAY_TYPE: {
        json a = json::array();
        for (const tinygltf::Value& e : v.Get<tinygltf::Value::Array>()) a.push_back(to_json(e));
        return a;
    }
    case tinygltf::OBJECT_TYPE: {
        json o = json::object();
        for (const auto& [k, e] : v.Get<tinygltf::Value::Object>()) o[k] = to_json(e);  // a std::map: sorted keys
        return o;
    }
    default: return nullptr;
    }
}

void put_extensions(json& o, const tinygltf::ExtensionMap& extensions) {
    if (extensions.empty()) return;
    json& e = o["extensions"];
    for (const auto& [name, value] : extensions) e[name] = to_json(value);
}

const char* type_name(int type) {
    switch (type) {
    case TINYGLTF_TYPE_SCALAR: return "SCALAR";
    case TINYGLTF_TYPE_VEC2: return "VEC2";
    case TINYGLTF_TYPE_VEC3: return "VEC3";
    case TINYGLTF_TYPE_VEC4: return "VEC4";
    case TINYGLTF_TYPE_MAT4: return "MAT4";
    default: throw Error("glTF writer: an accessor of an unknown type " + std::to_string(type));
    }
}

size_t element_bytes(const tinygltf::Accessor& a) {
    return static_cast<size_t>(tinygltf::GetComponentSizeInBytes(static_cast<uint32_t>(a.componentType)) *
                               tinygltf::GetNumComponentsInType(static_cast<uint32_t>(a.type)));
}

json node_json(const tinygltf::Node& n) {
    json o;
    if (!n.name.empty()) o["name"] = n.name;
    if (n.mesh >= 0) o["mesh"] = n.mesh;
    if (n.translation.size() == 3) o["translation"] = n.translation;
    if (n.rotation.size() == 4) o["rotation"] = n.rotation;
    if (n.scale.size() == 3) o["scale"] = n.scale;
    put_extensions(o, n.extensions);
    return o;
}

json mesh_json(const tinygltf::Mesh& m) {
    json o;
    if (!m.name.empty()) o["name"] = m.name;
    json& prims = o["primitives"] = json::array();
    for (const tinygltf::Primitive& p : m.primitives) {
        json q;
        json& attributes = q["attributes"] = json::object();
        for (const auto& [name, accessor] : p.attributes) attributes[name] = accessor;  // a std::map: sorted names
        if (p.indices >= 0) q["indices"] = p.indices;
        if (p.material >= 0) q["material"] = p.material;
        q["mode"] = p.mode;
        prims.push_back(std::move(q));
    }
    return o;
}

json material_json(const tinygltf::Material& m) {
    json o;
    if (!m.name.empty()) o["name"] = m.name;
    json pbr;
    if (m.pbrMetallicRoughness.baseColorFactor != std::vector<double>{1.0, 1.0, 1.0, 1.0})
        pbr["baseColorFactor"] = m.pbrMetallicRoughness.baseColorFactor;
    pbr["metallicFactor"] = m.pbrMetallicRoughness.metallicFactor;
    pbr["roughnessFactor"] = m.pbrMetallicRoughness.roughnessFactor;
    o["pbrMetallicRoughness"] = std::move(pbr);
    if (m.doubleSided) o["doubleSided"] = true;
    return o;
}

json accessor_json(const tinygltf::Accessor& a) {
    json o;
    o["bufferView"] = a.bufferView;
    if (a.byteOffset) o["byteOffset"] = a.byteOffset;
    o["componentType"] = a.componentType;
    if (a.normalized) o["normalized"] = true;
    o["count"] = a.count;
    o["type"] = type_name(a.type);
    if (!a.minValues.empty()) o["min"] = a.minValues;
    if (!a.maxValues.empty()) o["max"] = a.maxValues;
    return o;
}

json view_json(const tinygltf::BufferView& v) {
    json o;
    o["buffer"] = v.buffer;
    if (v.byteOffset) o["byteOffset"] = v.byteOffset;
    o["byteLength"] = v.byteLength;
    if (v.byteStride) o["byteStride"] = v.byteStride;
    if (v.target) o["target"] = v.target;
    return o;
}

void align4(std::vector<uint8_t>& b, uint8_t pad) {
    while (b.size() % 4) b.push_back(pad);
}

// Every view of `raw` encoded by meshoptimizer into `packed`; each view's JSON gains its
// EXT_meshopt_compression object and reads from the fallback buffer (1).
void compress_views(const tinygltf::Model& m, const std::vector<uint8_t>& raw, const std::vector<std::string>& filters, json& views,
                    std::vector<uint8_t>& packed) {
    std::vector<int> accessor_of(m.bufferViews.size(), -1);
    for (size_t a = 0; a < m.accessors.size(); ++a)
        if (const int v = m.accessors[a].bufferView; v >= 0 && accessor_of[static_cast<size_t>(v)] < 0) accessor_of[static_cast<size_t>(v)] = static_cast<int>(a);
    std::vector<unsigned> indices;
    for (size_t v = 0; v < m.bufferViews.size(); ++v) {
        const tinygltf::BufferView& view = m.bufferViews[v];
        if (accessor_of[v] < 0) throw Error("glTF writer: buffer view " + std::to_string(v) + " has no accessor to compress it by");
        const tinygltf::Accessor& a = m.accessors[static_cast<size_t>(accessor_of[v])];
        const uint8_t* src = raw.data() + view.byteOffset;
        const bool triangles = view.target == TINYGLTF_TARGET_ELEMENT_ARRAY_BUFFER;
        const size_t stride = triangles ? element_bytes(a) : (view.byteStride ? view.byteStride : element_bytes(a));
        align4(packed, 0);
        const size_t at = packed.size();
        if (triangles) {
            if (a.count % 3) throw Error("glTF writer: an index view of " + std::to_string(a.count) + " indices is not a triangle list");
            indices.resize(a.count);
            for (size_t k = 0; k < a.count; ++k) {
                uint16_t i16 = 0;
                uint32_t i32 = 0;
                if (stride == 2) std::memcpy(&i16, src + 2 * k, 2), indices[k] = i16;
                else std::memcpy(&i32, src + 4 * k, 4), indices[k] = i32;
            }
            packed.resize(at + meshopt_encodeIndexBufferBound(a.count, a.count ? *std::max_element(indices.begin(), indices.end()) + 1 : 0));
            packed.resize(at + meshopt_encodeIndexBuffer(packed.data() + at, packed.size() - at, indices.data(), a.count));
        } else {
            if (stride % 4 || stride > 256)
                throw Error("glTF writer: meshoptimizer cannot encode attributes " + std::to_string(stride) + " bytes apart");
            packed.resize(at + meshopt_encodeVertexBufferBound(a.count, stride));
            packed.resize(at + meshopt_encodeVertexBuffer(packed.data() + at, packed.size() - at, src, a.count, stride));
        }
        json& o = views[v];
        o["buffer"] = 1;
        json ext = {{"buffer", 0},
                    {"byteOffset", at},
                    {"byteLength", packed.size() - at},
                    {"byteStride", stride},
                    {"mode", triangles ? "TRIANGLES" : "ATTRIBUTES"},
                    {"count", a.count}};
        if (v < filters.size() && !filters[v].empty()) ext["filter"] = filters[v];
        o["extensions"]["EXT_meshopt_compression"] = std::move(ext);
    }
}

json model_json(const tinygltf::Model& m, bool meshopt, const std::vector<std::string>& filters, const std::vector<uint8_t>& raw,
               std::vector<uint8_t>& bin) {
    json j;
    j["asset"] = {{"version", m.asset.version.empty() ? "2.0" : m.asset.version}};
    if (!m.asset.generator.empty()) j["asset"]["generator"] = m.asset.generator;
    std::vector<std::string> used = m.extensionsUsed, required = m.extensionsRequired;
    if (meshopt) used.push_back("EXT_meshopt_compression"), required.push_back("EXT_meshopt_compression");
    if (!used.empty()) j["extensionsUsed"] = used;
    if (!required.empty()) j["extensionsRequired"] = required;
    if (!m.lights.empty()) {
        json lights = json::array();
        for (const tinygltf::Light& l : m.lights)
            lights.push_back({{"name", l.name}, {"type", l.type}, {"color", l.color}, {"intensity", l.intensity}});
        j["extensions"]["KHR_lights_punctual"]["lights"] = std::move(lights);
    }
    if (m.defaultScene >= 0) j["scene"] = m.defaultScene;
    for (const tinygltf::Scene& s : m.scenes) j["scenes"].push_back({{"nodes", s.nodes}});
    for (const tinygltf::Node& n : m.nodes) j["nodes"].push_back(node_json(n));
    for (const tinygltf::Mesh& mesh : m.meshes) j["meshes"].push_back(mesh_json(mesh));
    for (const tinygltf::Material& mat : m.materials) j["materials"].push_back(material_json(mat));
    for (const tinygltf::Accessor& a : m.accessors) j["accessors"].push_back(accessor_json(a));
    json views = json::array();
    for (const tinygltf::BufferView& v : m.bufferViews) views.push_back(view_json(v));
    json buffer = {{"byteLength", raw.size()}};
    if (!m.buffers.empty() && !m.buffers[0].name.empty()) buffer["name"] = m.buffers[0].name;
    if (raw.empty()) {
        // No data at all (glTF has no empty buffers).
    } else if (meshopt) {
        compress_views(m, raw, filters, views, bin);
        buffer["byteLength"] = bin.size();
        j["buffers"] = {buffer, {{"byteLength", raw.size()}, {"extensions", {{"EXT_meshopt_compression", {{"fallback", true}}}}}}};
    } else {
        bin = raw;
        j["buffers"] = {buffer};
    }
    if (!views.empty()) j["bufferViews"] = std::move(views);
    return j;
}

void put_u32(std::vector<uint8_t>& out, uint32_t v) {
    const uint8_t b[4] = {static_cast<uint8_t>(v), static_cast<uint8_t>(v >> 8), static_cast<uint8_t>(v >> 16), static_cast<uint8_t>(v >> 24)};
    out.insert(out.end(), b, b + 4);
}

} // namespace

std::vector<uint8_t> write_glb(const tinygltf::Model& model, bool meshopt, const std::vector<std::string>& filters) {
    static const std::vector<uint8_t> kNoData;
    const std::vector<uint8_t>& raw = model.buffers.empty() ? kNoData : model.buffers[0].data;
    std::vector<uint8_t> bin;
    const std::string text = model_json(model, meshopt, filters, raw, bin).dump();
    std::vector<uint8_t> json_chunk(text.begin(), text.end());
    align4(json_chunk, ' ');  // the JSON chunk is padded with spaces, the binary one with zeros
    align4(bin, 0);
    std::vector<uint8_t> out;
    out.reserve(12 + 8 + json_chunk.size() + 8 + bin.size());
    put_u32(out, 0x46546C67);  // "glTF"
    put_u32(out, 2);
    put_u32(out, static_cast<uint32_t>(12 + 8 + json_chunk.size() + (bin.empty() ? 0 : 8 + bin.size())));
    put_u32(out, static_cast<uint32_t>(json_chunk.size()));
    put_u32(out, 0x4E4F534A);  // "JSON"
    out.insert(out.end(), json_chunk.begin(), json_chunk.end());
    if (!bin.empty()) {
        put_u32(out, static_cast<uint32_t>(bin.size()));
        put_u32(out, 0x004E4942);  // "BIN\0"
        out.insert(out.end(), bin.begin(), bin.end());
    }
    return out;
}

} // namespace patchwork::glb
