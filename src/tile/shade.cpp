#include "patchwork/shade.hpp"

#include <glm/geometric.hpp>

#include <cmath>

namespace patchwork {

glm::vec3 face_normal(const glm::vec3& a, const glm::vec3& b, const glm::vec3& c) {
    // In double: the edges of a thin triangle cancel badly in float.
    const double ux = b.x - a.x, uy = b.y - a.y, uz = b.z - a.z;
    const double vx = c.x - a.x, vy = c.y - a.y, vz = c.z - a.z;
    const double nx = uy * vz - uz * vy, ny = uz * vx - ux * vz, nz = ux * vy - uy * vx;
    const double len = std::sqrt(nx * nx + ny * ny + nz * nz);
    if (!(len > 0.0)) return {0.0f, 1.0f, 0.0f};
    return {static_cast<float>(nx / len), static_cast<float>(ny / len), static_cast<float>(nz / len)};
}

void shade(BuildContext& ctx, const ColorMapper& mapper, TileMesh& mesh) {
    ScopedStageTimer timer(ctx, Stage::Shade);
    const size_t n = mesh.triangle_count();
    mesh.face_normals.resize(n);
    mesh.face_colors.resize(n);
    for (size_t t = 0; t < n; ++t) {
        const glm::vec3& a = mesh.positions[mesh.indices[3 * t]];
        const glm::vec3& b = mesh.positions[mesh.indices[3 * t + 1]];
        const glm::vec3& c = mesh.positions[mesh.indices[3 * t + 2]];
        const glm::vec3 nrm = face_normal(a, b, c);
        const double centroid_y = (static_cast<double>(a.y) + b.y + c.y) / 3.0;
        mesh.face_normals[t] = nrm;
        mesh.face_colors[t] = mapper.color(centroid_y, nrm);
    }
}

} // namespace patchwork
