#include "patchwork/gltf_scene.hpp"

#include "patchwork/error.hpp"
#include "patchwork/models.hpp"
#include "patchwork/scene_file.hpp"

#include "scene/glb_builder.hpp"

#include <glm/geometric.hpp>
#define GLM_ENABLE_EXPERIMENTAL  // glm::rotation
#include <glm/gtx/quaternion.hpp>

#include <cmath>
#include <cstring>

namespace patchwork {


GltfSummary write_scene_glb(std::ostream& out, std::span<const Tile> tiles, const TileRegion& region, GltfInstancing instancing,
                            bool quantize, const CloudMeshFn& cloud_mesh, TileCompression compression) {
    using namespace glb;
    VertexFormat format;
    format.quantize = quantize;
    format.meshopt = compression == TileCompression::Meshopt;
    GlbBuilder b(format);
    tinygltf::Scene scene;
    const auto offset_of = [&](const Tile& t) {
        return glm::dvec3(static_cast<double>(t.key.x - region.x0) * t.size_m, 0.0, static_cast<double>(t.key.z - region.z0) * t.size_m);
    };
    const int ground = b.material("terrain", 0.95), water = b.material("water", 0.15), cloud_mat = b.material("cloud", 1.0);

    std::vector<MeshPart> terrain, waters;
    for (const Tile& t : tiles) {
        terrain.emplace_back(&t.terrain, offset_of(t));
        waters.emplace_back(&t.water, offset_of(t));
    }
    for (auto [name, parts, mat] : {std::tuple("terrain", &terrain, ground), std::tuple("water", &waters, water)}) {
        const int node = b.mesh_node(name, *parts, mat);
        if (node >= 0) scene.nodes.push_back(node);
    }

    GltfSummary s;
    // One instanced node per model kind.
    for (int k = 0; k < static_cast<int>(ModelKind::Cloud); ++k) {
        const ModelKind kind = static_cast<ModelKind>(k);
        InstanceArrays instances;
        for (const Tile& t : tiles)
            for (const Instance& i : t.objects.items)
                if (i.kind == kind) instances.add(i, offset_of(t));
        if (instancing == GltfInstancing::Nodes) {
            for (const int node : b.instance_nodes(kind, instances, ground)) scene.nodes.push_back(node);
        } else {
            const int node = b.instanced_node(kind, instances, ground);
            if (node < 0) continue;
            scene.nodes.push_back(node);
        }
        s.instances += instances.count();
    }
    // Clouds: every one its own shape, so its own mesh and node.
    for (const Tile& t : tiles)
        for (const Instance& i : t.objects.items) {
            if (i.kind != ModelKind::Cloud || !cloud_mesh) continue;
            const TileMesh cloud = cloud_mesh(i.variant);
            const MeshPart part{&cloud, glm::dvec3(0.0)};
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
    m.extensionsUsed = {"KHR_lights_punctual"};
    if (instancing == GltfInstancing::Gpu) m.extensionsUsed.insert(m.extensionsUsed.begin(), "EXT_mesh_gpu_instancing");
    m.buffers[0].name = "scene";
    b.write(out);
    s.meshes = m.meshes.size();
    s.nodes = m.nodes.size();
    s.triangles = b.triangles();
    return s;
}

} // namespace patchwork
