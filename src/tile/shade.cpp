#include "tile/shade.hpp"

#include <glm/geometric.hpp>

#include <cmath>

namespace patchwork {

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
