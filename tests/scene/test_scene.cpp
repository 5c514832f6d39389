// Scene output: the procedural models, scene.json and the glTF file.
#include "patchwork/error.hpp"
#include "patchwork/models.hpp"
#include "patchwork/obj.hpp"
#include "patchwork/region.hpp"
#include "patchwork/scene_file.hpp"

#include "support/test_support.hpp"
#include "support/watertight.hpp"

using patchwork::test::open_edges;
using patchwork::test::signed_volume;

#include <gtest/gtest.h>
#include <tiny_gltf.h>

#include <glm/geometric.hpp>

#include <algorithm>
#include <bit>
#include <cmath>
#include <cstring>
#include <fstream>
#include <map>
#include <sstream>
#include <tuple>

using namespace patchwork;

TEST(Models, EveryModelIsClosedAndFacesOutward) {
    for (int k = 0; k < static_cast<int>(ModelKind::Cloud); ++k) {
        const TileMesh m = make_model(static_cast<ModelKind>(k));
        ASSERT_GT(m.triangle_count(), 10u) << model_name(static_cast<ModelKind>(k));
        EXPECT_EQ(open_edges(m), 0) << model_name(static_cast<ModelKind>(k));
        EXPECT_GT(signed_volume(m), 0.0) << model_name(static_cast<ModelKind>(k));
        for (const glm::vec3& p : m.positions) EXPECT_GE(p.y, -1e-6f) << "models stand on their base";
    }
    // Sheep are mostly white fleece (by area).
    const TileMesh sheep = make_model(ModelKind::Sheep);
    double white = 0.0, total = 0.0;
    for (size_t t = 0; t < sheep.triangle_count(); ++t) {
        const glm::vec3 &a = sheep.positions[sheep.indices[3 * t]], &b = sheep.positions[sheep.indices[3 * t + 1]], &c = sheep.positions[sheep.indices[3 * t + 2]];
        const double area = 0.5 * glm::length(glm::cross(b - a, c - a));
        const auto col = sheep.face_colors[t];
        total += area;
        white += (col.r > 200 && col.g > 200 && col.b > 200) ? area : 0.0;
    }
    EXPECT_GT(white, 0.6 * total);
}

TEST(Scene, ObjExportWritesASceneFileThatParsesBackWithEveryObject) {
    test::TempDir dir;
    std::string out;
    ASSERT_EQ(test::run_patchwork("export --region 0:1,0:1 --out '" + dir.path().string() + "'", out), 0) << out;
    const SceneFile scene = SceneFile::read((dir.path() / "scene.json").string());
    size_t expected = 0;
    for (const Tile& t : build_tiles(WorldParams{}, TileRegion{0, 1, 0, 1}.coords(), 0)) expected += t.objects.items.size();
    EXPECT_EQ(scene.entities().size(), expected);
    EXPECT_GT(expected, 50u);
    std::map<std::string, int> kinds;
    for (const auto& e : scene.entities()) {
        ++kinds[e.model.rfind("cloud_", 0) == 0 ? "cloud" : e.model];
        EXPECT_NEAR(glm::length(glm::vec4(e.rotation.w, e.rotation.x, e.rotation.y, e.rotation.z)), 1.0f, 1e-5f);
        EXPECT_GE(e.position.x, 0.0);
        EXPECT_LT(e.position.x, 512.0);
    }
    EXPECT_GT(kinds["hedgerow_tree"], 0);
    EXPECT_GT(kinds["sheep"], 0);
    for (const auto& [name, file] : scene.models()) {
        const ObjData d = read_obj((dir.path() / file).string());
        EXPECT_GT(d.indices.size(), 0u) << file;
    }
    EXPECT_LT(scene.sun().direction.y, 0.0f) << "the sun shines down";
}

namespace {

/// Whether the Khronos glTF validator is there (scripts/test.sh installs it with npm).
bool validator_installed() { return std::filesystem::exists(PATCHWORK_SOURCE_DIR "/tests/gltf/node_modules/gltf-validator"); }

/// Exports the 2x2 tiles south-west of the origin as dir/scene.glb with the extra `flags`;
/// returns the file's path, or "" (and a failure) when the export fails.
std::string export_gltf(const test::TempDir& dir, const std::string& flags) {
    std::string out;
    const int status = test::run_patchwork("export --region -1:0,-1:0 --format gltf " + flags + " --out '" + dir.path().string() + "'", out);
    EXPECT_EQ(status, 0) << out;
    const std::filesystem::path glb = dir.path() / "scene.glb";
    EXPECT_TRUE(std::filesystem::exists(glb));
    return status == 0 ? glb.string() : std::string();
}

/// The validator ran, exited 0 and reported 0 errors and 0 warnings.
::testing::AssertionResult passes_validator(const std::string& glb) {
    std::string report;
    const int status = test::run_command("node '" PATCHWORK_SOURCE_DIR "/tests/gltf/validate.cjs' '" + glb + "'", report);
    if (status != 0 || report.find("errors 0 warnings 0") == std::string::npos)
        return ::testing::AssertionFailure() << "validator exit " << status << ": " << report;
    return ::testing::AssertionSuccess();
}

} // namespace

TEST(Scene, SceneFilesOfVersion1And2ReadTheirQuaternionsInTheirOwnOrder) {
    // A turn of 60 degrees about +y: (x, y, z, w) = (0, sin 30°, 0, cos 30°).
    const double s = 0.5, c = std::sqrt(0.75);
    test::TempDir dir;
    const auto write = [&](const std::string& name, int version, const std::string& rotation) {
        const std::string path = (dir.path() / name).string();
        std::ofstream(path) << "{\"format\": \"patchwork-scene\", \"version\": " << version
                            << ", \"light\": {\"type\": \"directional\", \"direction\": [0, -1, 0], \"color\": [1, 1, 1], "
                               "\"intensity\": 2146}, \"models\": {\"sheep\": \"models/sheep.obj\"}, \"instances\": "
                               "[{\"model\": \"sheep\", \"position\": [1, 2, 3], \"rotation\": "
                            << rotation << ", \"scale\": 1}]}";
        return path;
    };
    const auto text = [](double a, double b, double x, double d) {
        std::ostringstream o;
        o.precision(17);
        o << "[" << a << ", " << b << ", " << x << ", " << d << "]";
        return o.str();
    };
    for (const auto& [file, version, rotation] : {std::tuple{"v1.json", 1, text(c, 0, s, 0)},   // [w, x, y, z]
                                                  std::tuple{"v2.json", 2, text(0, s, 0, c)}}) { // [x, y, z, w]
        const SceneFile scene = SceneFile::read(write(file, version, rotation));
        ASSERT_EQ(scene.entities().size(), 1u) << file;
        const glm::quat q = scene.entities()[0].rotation;
        EXPECT_NEAR(q.w, c, 1e-6) << file;
        EXPECT_NEAR(q.y, s, 1e-6) << file;
        EXPECT_NEAR(q.x, 0.0, 1e-9) << file;
        EXPECT_NEAR(q.z, 0.0, 1e-9) << file;
    }
    EXPECT_THROW(SceneFile::read(write("v3.json", 3, text(0, s, 0, c))), Error) << "an unknown version is refused";
}

TEST(Scene, TheGltfOfA2x2RegionPassesTheKhronosValidator) {
    ASSERT_TRUE(validator_installed()) << "gltf-validator is not installed: scripts/test.sh installs it with npm";
    test::TempDir dir;
    const std::string glb = export_gltf(dir, "");
    ASSERT_FALSE(glb.empty());
    EXPECT_TRUE(passes_validator(glb));
}

TEST(Scene, QuantizedGltfIsSmallerPassesTheValidatorAndKeepsTheTerrainWithinOneStep) {
    ASSERT_TRUE(validator_installed());
    test::TempDir plain, quantized;
    const std::string pglb = export_gltf(plain, ""), qglb = export_gltf(quantized, "--quantize");
    ASSERT_FALSE(pglb.empty());
    ASSERT_FALSE(qglb.empty());
    EXPECT_TRUE(passes_validator(qglb));
    const auto plain_bytes = std::filesystem::file_size(pglb);
    const auto quantized_bytes = std::filesystem::file_size(qglb);
    EXPECT_LT(quantized_bytes, plain_bytes * 9 / 10) << plain_bytes << " bytes plain";  // 2x2 tiles: 13% smaller; 8x8: 24%

    tinygltf::TinyGLTF loader;
    tinygltf::Model p, q;
    std::string err, warn;
    ASSERT_TRUE(loader.LoadBinaryFromFile(&p, &err, &warn, pglb)) << err;
    ASSERT_TRUE(loader.LoadBinaryFromFile(&q, &err, &warn, qglb)) << err;
    EXPECT_EQ(std::count(q.extensionsRequired.begin(), q.extensionsRequired.end(), "KHR_mesh_quantization"), 1);
    EXPECT_EQ(std::count(p.extensionsUsed.begin(), p.extensionsUsed.end(), "KHR_mesh_quantization"), 0);
    // The terrain node of each: dequantized positions within one step of the float ones.
    const auto terrain = [](const tinygltf::Model& m) -> const tinygltf::Node& {
        return *std::find_if(m.nodes.begin(), m.nodes.end(), [](const tinygltf::Node& n) { return n.name == "terrain"; });
    };
    const tinygltf::Node &pn = terrain(p), &qn = terrain(q);
    const tinygltf::Primitive &pp = p.meshes[pn.mesh].primitives[0], &qp = q.meshes[qn.mesh].primitives[0];
    ASSERT_GE(pp.indices, 0) << "meshes are indexed";
    const tinygltf::Accessor &pa = p.accessors[pp.attributes.at("POSITION")], &qa = q.accessors[qp.attributes.at("POSITION")];
    ASSERT_EQ(qa.componentType, TINYGLTF_COMPONENT_TYPE_UNSIGNED_SHORT);
    ASSERT_EQ(qa.count, pa.count) << "the same welded vertices";
    ASSERT_EQ(qn.scale.size(), 3u);
    ASSERT_EQ(qn.translation.size(), 3u);
    const auto element = [](const tinygltf::Model& m, const tinygltf::Accessor& a, size_t k) {
        const tinygltf::BufferView& v = m.bufferViews[a.bufferView];
        const size_t stride = v.byteStride ? v.byteStride : (a.componentType == TINYGLTF_COMPONENT_TYPE_FLOAT ? 12 : 6);
        return m.buffers[v.buffer].data.data() + v.byteOffset + a.byteOffset + k * stride;
    };
    double worst = 0.0, step = 0.0;
    for (int c = 0; c < 3; ++c) step = std::max(step, qn.scale[c]);
    for (size_t k = 0; k < pa.count; ++k) {
        float f[3];
        uint16_t u[3];
        std::memcpy(f, element(p, pa, k), sizeof f);
        std::memcpy(u, element(q, qa, k), sizeof u);
        for (int c = 0; c < 3; ++c) worst = std::max(worst, std::abs(qn.translation[c] + qn.scale[c] * u[c] - f[c]));
    }
    EXPECT_LE(worst, 0.5 * step + 1e-4) << "dequantized terrain within half a step (" << step << " m) of the float one";
    EXPECT_LT(step, 0.02) << "a 2x2 region quantizes in centimetres";
}

TEST(Scene, NodeInstancingWritesOneNodePerTreeAndSheepSharingTheirMeshes) {
    // For glTF clients without EXT_mesh_gpu_instancing (Blender 3.4 drops those trees silently).
    ASSERT_TRUE(validator_installed());
    test::TempDir gpu, nodes;
    const std::string gglb = export_gltf(gpu, ""), nglb = export_gltf(nodes, "--instancing nodes");
    ASSERT_FALSE(gglb.empty());
    ASSERT_FALSE(nglb.empty());
    EXPECT_TRUE(passes_validator(nglb));

    tinygltf::TinyGLTF loader;
    tinygltf::Model g, n;
    std::string err, warn;
    ASSERT_TRUE(loader.LoadBinaryFromFile(&g, &err, &warn, gglb)) << err;
    ASSERT_TRUE(loader.LoadBinaryFromFile(&n, &err, &warn, nglb)) << err;
    size_t instances = 0;
    for (const tinygltf::Node& node : g.nodes)
        if (node.extensions.count("EXT_mesh_gpu_instancing"))
            instances += g.accessors[static_cast<size_t>(node.extensions.at("EXT_mesh_gpu_instancing").Get("attributes").Get("TRANSLATION").GetNumberAsInt())].count;
    ASSERT_GT(instances, 0u);
    std::map<int, size_t> per_mesh;
    for (const tinygltf::Node& node : n.nodes) {
        EXPECT_EQ(node.extensions.count("EXT_mesh_gpu_instancing"), 0u) << node.name;
        if (node.name.find('_') != std::string::npos && node.name.rfind("cloud_", 0) != 0 && node.mesh >= 0) ++per_mesh[node.mesh];
    }
    size_t placed = 0;
    for (const auto& [mesh, count] : per_mesh) placed += count;
    EXPECT_EQ(placed, instances) << "one node per tree and sheep";
    EXPECT_LE(per_mesh.size(), 4u) << "the instances of a kind share its one mesh";
    EXPECT_EQ(std::count(n.extensionsUsed.begin(), n.extensionsUsed.end(), "EXT_mesh_gpu_instancing"), 0);
}
