#include "patchwork/gltf_scene.hpp"

#include "patchwork/cloud_model.hpp"
#include "patchwork/error.hpp"
#include "patchwork/models.hpp"
#include "patchwork/scene_file.hpp"

#include <tiny_gltf.h>

#include <glm/geometric.hpp>
#define GLM_ENABLE_EXPERIMENTAL  // glm::rotation
#include <glm/gtx/quaternion.hpp>

#include <cmath>
#include <cstring>

namespace patchwork {

namespace {

constexpr int kFloat = TINYGLTF_COMPONENT_TYPE_FLOAT;

// sRGB 8-bit to linear (glTF's vertex colours are linear). Output only: never tile content.
float linear(uint8_t c) {
    const double v = c / 255.0;
    return static_cast<float>(v <= 0.04045 ? v / 12.92 : std::pow((v + 0.055) / 1.055, 2.4));
}

class GlbBuilder {
public:
    GlbBuilder() { m_.buffers.emplace_back(); m_.asset.version = "2.0"; m_.asset.generator = "Patchwork"; }

    // Appends a 4-byte aligned block and a bufferView over it.
    int view(const void* data, size_t bytes, int target) {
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
    int accessor(const std::vector<float>& values, int type, int components, bool minmax, int target) {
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
    int material(const std::string& name, double roughness) {
        tinygltf::Material mat;
        mat.name = name;
        mat.pbrMetallicRoughness.metallicFactor = 0.0;
        mat.pbrMetallicRoughness.roughnessFactor = roughness;
        mat.doubleSided = false;
        m_.materials.push_back(mat);
        return static_cast<int>(m_.materials.size() - 1);
    }
    // A flat-shaded mesh from placed TileMeshes: three vertices per triangle, each with its face's
    // normal and colour. Returns -1 when there is no triangle.
    int mesh(const std::string& name, std::span<const std::pair<const TileMesh*, glm::dvec3>> parts, int material) {
        std::vector<float> pos, nrm, col;
        for (const auto& [tm, offset] : parts)
            for (size_t t = 0; t < tm->triangle_count(); ++t)
                for (int c = 0; c < 3; ++c) {
                    const glm::vec3& p = tm->positions[tm->indices[3 * t + c]];
                    pos.insert(pos.end(), {static_cast<float>(offset.x + p.x), static_cast<float>(offset.y + p.y), static_cast<float>(offset.z + p.z)});
                    const glm::vec3& n = tm->face_normals[t];
                    nrm.insert(nrm.end(), {n.x, n.y, n.z});
                    const glm::u8vec3 k = tm->face_colors[t];
                    col.insert(col.end(), {linear(k.r), linear(k.g), linear(k.b)});
                }
        if (pos.empty()) return -1;
        triangles_ += pos.size() / 9;
        tinygltf::Primitive prim;
        prim.mode = TINYGLTF_MODE_TRIANGLES;
        prim.material = material;
        prim.attributes["POSITION"] = accessor(pos, TINYGLTF_TYPE_VEC3, 3, true, TINYGLTF_TARGET_ARRAY_BUFFER);
        prim.attributes["NORMAL"] = accessor(nrm, TINYGLTF_TYPE_VEC3, 3, false, TINYGLTF_TARGET_ARRAY_BUFFER);
        prim.attributes["COLOR_0"] = accessor(col, TINYGLTF_TYPE_VEC3, 3, false, TINYGLTF_TARGET_ARRAY_BUFFER);
        tinygltf::Mesh mesh;
        mesh.name = name;
        mesh.primitives.push_back(prim);
        m_.meshes.push_back(mesh);
        return static_cast<int>(m_.meshes.size() - 1);
    }
    int node(tinygltf::Node n) {
        m_.nodes.push_back(std::move(n));
        return static_cast<int>(m_.nodes.size() - 1);
    }
    tinygltf::Model& model() { return m_; }
    size_t triangles() const { return triangles_; }

private:
    tinygltf::Model m_;
    size_t triangles_ = 0;
};

} // namespace

GltfSummary write_scene_glb(std::ostream& out, std::span<const Tile> tiles, const TileRegion& region) {
    GlbBuilder b;
    tinygltf::Scene scene;
    const auto offset_of = [&](const Tile& t) {
        return glm::dvec3(static_cast<double>(t.key.x - region.x0) * t.size_m, 0.0, static_cast<double>(t.key.z - region.z0) * t.size_m);
    };
    const int ground = b.material("terrain", 0.95), water = b.material("water", 0.15), cloud_mat = b.material("cloud", 1.0);

    std::vector<std::pair<const TileMesh*, glm::dvec3>> terrain, waters;
    for (const Tile& t : tiles) {
        terrain.emplace_back(&t.terrain, offset_of(t));
        waters.emplace_back(&t.water, offset_of(t));
    }
    for (auto [name, parts, mat] : {std::tuple("terrain", &terrain, ground), std::tuple("water", &waters, water)}) {
        const int mesh = b.mesh(name, *parts, mat);
        if (mesh < 0) continue;
        tinygltf::Node n;
        n.name = name;
        n.mesh = mesh;
        scene.nodes.push_back(b.node(n));
    }

    GltfSummary s;
    // One instanced node per model kind.
    for (int k = 0; k < static_cast<int>(ModelKind::Cloud); ++k) {
        const ModelKind kind = static_cast<ModelKind>(k);
        std::vector<float> tr, rot, sc;
        for (const Tile& t : tiles)
            for (const Instance& i : t.objects.items) {
                if (i.kind != kind) continue;
                const glm::dvec3 p = offset_of(t) + glm::dvec3(i.position);
                const glm::quat q = instance_rotation(i);
                tr.insert(tr.end(), {static_cast<float>(p.x), static_cast<float>(p.y), static_cast<float>(p.z)});
                rot.insert(rot.end(), {q.x, q.y, q.z, q.w});
                sc.insert(sc.end(), {i.scale, i.scale, i.scale});
            }
        if (tr.empty()) continue;
        const TileMesh model = make_model(kind);
        const std::pair<const TileMesh*, glm::dvec3> part{&model, glm::dvec3(0.0)};
        tinygltf::Node n;
        n.name = model_name(kind);
        n.mesh = b.mesh(model_name(kind), {&part, 1}, ground);
        tinygltf::Value::Object attributes;
        attributes["TRANSLATION"] = tinygltf::Value(b.accessor(tr, TINYGLTF_TYPE_VEC3, 3, false, 0));
        attributes["ROTATION"] = tinygltf::Value(b.accessor(rot, TINYGLTF_TYPE_VEC4, 4, false, 0));
        attributes["SCALE"] = tinygltf::Value(b.accessor(sc, TINYGLTF_TYPE_VEC3, 3, false, 0));
        tinygltf::Value::Object ext;
        ext["attributes"] = tinygltf::Value(attributes);
        n.extensions["EXT_mesh_gpu_instancing"] = tinygltf::Value(ext);
        scene.nodes.push_back(b.node(n));
        s.instances += tr.size() / 3;
    }
    // Clouds: every one its own shape, so its own mesh and node.
    for (const Tile& t : tiles)
        for (const Instance& i : t.objects.items) {
            if (i.kind != ModelKind::Cloud) continue;
            const TileMesh cloud = make_cloud(i.variant);
            const std::pair<const TileMesh*, glm::dvec3> part{&cloud, glm::dvec3(0.0)};
            tinygltf::Node n;
            n.name = "cloud_" + std::to_string(i.variant);
            n.mesh = b.mesh(n.name, {&part, 1}, cloud_mat);
            if (n.mesh < 0) continue;
            const glm::dvec3 p = offset_of(t) + glm::dvec3(i.position);
            const glm::quat q = instance_rotation(i);
            n.translation = {p.x, p.y, p.z};
            n.rotation = {q.x, q.y, q.z, q.w};
            n.scale = {i.scale, i.scale, i.scale};
            scene.nodes.push_back(b.node(n));
            ++s.instances;
        }

    // The sun: a directional light shines along the node's -z; turn -z onto its direction.
    const SceneFile::Sun sun;
    tinygltf::Light light;
    light.name = "sun";
    light.type = "directional";
    light.color = {sun.color.r, sun.color.g, sun.color.b};
    light.intensity = sun.intensity;
    b.model().lights.push_back(light);
    tinygltf::Node sun_node;
    sun_node.name = "sun";
    const glm::quat q = glm::rotation(glm::vec3(0, 0, -1), glm::normalize(sun.direction));
    sun_node.rotation = {q.x, q.y, q.z, q.w};
    tinygltf::Value::Object light_ref;
    light_ref["light"] = tinygltf::Value(0);
    sun_node.extensions["KHR_lights_punctual"] = tinygltf::Value(light_ref);
    scene.nodes.push_back(b.node(sun_node));

    tinygltf::Model& m = b.model();
    m.scenes.push_back(scene);
    m.defaultScene = 0;
    m.extensionsUsed = {"EXT_mesh_gpu_instancing", "KHR_lights_punctual"};
    m.buffers[0].name = "scene";
    tinygltf::TinyGLTF writer;
    if (!writer.WriteGltfSceneToStream(&m, out, false, true)) throw Error("tinygltf could not write the scene");
    s.meshes = m.meshes.size();
    s.nodes = m.nodes.size();
    s.triangles = b.triangles();
    return s;
}

} // namespace patchwork
