// The only file that includes OpenVDB (DESIGN.md §3).
#include "patchwork/cloud_model.hpp"

#include "patchwork/hash.hpp"
#include "tile/face_normal.hpp"

#include <openvdb/openvdb.h>
#include <openvdb/tools/Composite.h>
#include <openvdb/tools/LevelSetSphere.h>
#include <openvdb/tools/VolumeToMesh.h>

#include <glm/geometric.hpp>

#include <mutex>

namespace patchwork {

TileMesh make_cloud(uint32_t variant, float voxel_m) {
    static std::once_flag once;
    std::call_once(once, [] { openvdb::initialize(); });

    // Voxels of 2 m and an adaptivity of 0.6 keep the facets large: the low-poly look.
    const float kVoxel = voxel_m;
    const auto u = [&](int k) { return static_cast<float>(hash_to_unit(hash_coords(variant, HashPurpose::Cloud, k))); };
    const int puffs = 4 + static_cast<int>(u(0) * 5.0f);  // 4..8
    const float length = 18.0f + 20.0f * u(1);           // half-length along x
    openvdb::FloatGrid::Ptr cloud;
    for (int k = 0; k < puffs; ++k) {
        const float t = puffs > 1 ? static_cast<float>(k) / static_cast<float>(puffs - 1) : 0.5f;
        // Big puffs in the middle, small at the ends; the bottom is flatter than the top.
        const float radius = (7.0f + 7.0f * u(10 + k)) * (1.0f - 0.45f * std::abs(2.0f * t - 1.0f));
        const openvdb::Vec3f centre((2.0f * t - 1.0f) * length, (u(20 + k) - 0.3f) * 5.0f, (u(30 + k) - 0.5f) * 14.0f);
        auto sphere = openvdb::tools::createLevelSetSphere<openvdb::FloatGrid>(radius, centre, kVoxel, 3.0f);
        if (!cloud) cloud = sphere;
        else openvdb::tools::csgUnion(*cloud, *sphere);
    }
    std::vector<openvdb::Vec3s> points;
    std::vector<openvdb::Vec3I> triangles;
    std::vector<openvdb::Vec4I> quads;
    openvdb::tools::volumeToMesh(*cloud, points, triangles, quads, 0.0, 0.6);

    TileMesh m;
    m.positions.reserve(points.size());
    for (const openvdb::Vec3s& p : points) m.positions.emplace_back(p.x(), p.y(), p.z());
    glm::vec3 centre(0.0f);
    for (const glm::vec3& p : m.positions) centre += p;
    if (!m.positions.empty()) centre /= static_cast<float>(m.positions.size());
    // Faces outward (away from the cloud's centre), white above, grey below.
    const auto add = [&](uint32_t a, uint32_t b, uint32_t c) {
        glm::vec3 n = face_normal(m.positions[a], m.positions[b], m.positions[c]);
        const glm::vec3 mid = (m.positions[a] + m.positions[b] + m.positions[c]) / 3.0f;
        if (glm::dot(n, mid - centre) < 0.0f) std::swap(b, c), n = -n;
        m.indices.insert(m.indices.end(), {a, b, c});
        m.face_normals.push_back(n);
        const uint8_t shade = static_cast<uint8_t>(214.0f + 38.0f * std::max(0.0f, n.y));
        m.face_colors.emplace_back(shade, shade, static_cast<uint8_t>(std::min(255, shade + 4)));
    };
    for (const openvdb::Vec3I& t : triangles) add(t[0], t[1], t[2]);
    for (const openvdb::Vec4I& q : quads) add(q[0], q[1], q[2]), add(q[0], q[2], q[3]);
    return m;
}

} // namespace patchwork
