#include "tile/mesh_error.hpp"

#include <algorithm>
#include <cmath>

namespace patchwork {

MeshError measure_grid_error(const GridView& g, std::span<const glm::vec3> positions,
                             std::span<const uint32_t> indices, std::vector<float>* per_sample) {
    const int w = g.width, hgt = g.height;
    std::vector<float> local;
    std::vector<float>& err = per_sample ? *per_sample : local;
    err.assign(static_cast<size_t>(w) * hgt, -1.0f);

    for (size_t t = 0; t + 2 < indices.size(); t += 3) {
        const glm::vec3& a = positions[indices[t]];
        const glm::vec3& b = positions[indices[t + 1]];
        const glm::vec3& c = positions[indices[t + 2]];
        const double ax = a.x, az = a.z, bx = b.x, bz = b.z, cx = c.x, cz = c.z;
        const double area = (bx - ax) * (cz - az) - (bz - az) * (cx - ax);
        if (area == 0.0) continue;
        const double eps = 1e-7 * std::abs(area);
        const int i0 = std::max(0, static_cast<int>(std::floor(std::min({ax, bx, cx}) - 1e-6)));
        const int i1 = std::min(w - 1, static_cast<int>(std::ceil(std::max({ax, bx, cx}) + 1e-6)));
        const int j0 = std::max(0, static_cast<int>(std::floor(std::min({az, bz, cz}) - 1e-6)));
        const int j1 = std::min(hgt - 1, static_cast<int>(std::ceil(std::max({az, bz, cz}) + 1e-6)));
        // The barycentric weights are affine in (i, j): wa = ka0 + kai*i + kaj*j, likewise wb;
        // stepping them along a row costs one add each.
        const double kai = -(cz - bz) / area, kaj = (cx - bx) / area, ka0 = (bx * cz - bz * cx) / area;
        const double kbi = -(az - cz) / area, kbj = (ax - cx) / area, kb0 = (cx * az - cz * ax) / area;
        const double tol = eps / std::abs(area);
        for (int j = j0; j <= j1; ++j) {
            double wa = ka0 + kai * i0 + kaj * j;
            double wb = kb0 + kbi * i0 + kbj * j;
            float* row = err.data() + static_cast<size_t>(j) * w;
            for (int i = i0; i <= i1; ++i, wa += kai, wb += kbi) {
                const double wc = 1.0 - wa - wb;
                if (wa < -tol || wb < -tol || wc < -tol || row[i] >= 0.0f) continue;
                const double h = wa * a.y + wb * b.y + wc * c.y;
                row[i] = static_cast<float>(std::abs(h - static_cast<double>(g.at(i, j))));
            }
        }
    }

    MeshError r;
    double sum2 = 0.0;
    for (float e : err) {
        if (e < 0.0f) {
            ++r.uncovered;
            continue;
        }
        ++r.samples;
        r.max_m = std::max(r.max_m, static_cast<double>(e));
        sum2 += static_cast<double>(e) * e;
    }
    r.rms_m = r.samples ? std::sqrt(sum2 / static_cast<double>(r.samples)) : 0.0;
    return r;
}

MeshError measure_mesh_error(const HeightGrid& g, const TileMesh& mesh, std::vector<float>* per_sample) {
    std::vector<glm::vec3> samples(mesh.positions.size());
    const double inv = 1.0 / g.spacing_m;
    for (size_t k = 0; k < samples.size(); ++k)
        samples[k] = glm::vec3(static_cast<float>(mesh.positions[k].x * inv), mesh.positions[k].y,
                               static_cast<float>(mesh.positions[k].z * inv));
    return measure_grid_error(g.tile_view(), samples, mesh.indices, per_sample);
}

} // namespace patchwork
