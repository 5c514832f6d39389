#include "lod/lod_stitch.hpp"

#include "world/field_map.hpp"
#include "tile/face_normal.hpp"

#include <algorithm>
#include <cmath>
#include <map>

namespace patchwork {

namespace {

// A border vertex in exact world terms: its global (level-0) sample position.
struct GlobalPoint {
    int64_t gx, gz;
    friend auto operator<=>(const GlobalPoint&, const GlobalPoint&) = default;
};

struct TileFrame {
    const Tile* tile;
    int level;
    int64_t step, ix0, iz0, n1;  // n1: samples - 1
    double spacing;              // metres between this tile's samples
    // Border vertex b's global position.
    GlobalPoint global(uint32_t b) const {
        const glm::vec3& p = tile->terrain.positions[b];
        const int64_t i = std::llround(p.x / spacing), j = std::llround(p.z / spacing);
        return {ix0 + i * step, iz0 + j * step};
    }
};

// The drawn set as the join sees it: each tile's frame, and which level is drawn where.
class DrawnSet {
public:
    DrawnSet(const WorldParams& params, std::span<const Tile* const> tiles) : n1_(params.tile.samples - 1) {
        for (size_t k = 0; k < tiles.size(); ++k) {
            const Tile& t = *tiles[k];
            index_[t.key] = k;
            const int64_t step = t.key.span();
            frames_.push_back({&t, t.key.level, step, t.key.x * step * n1_, t.key.z * step * n1_, n1_,
                               params.sample_spacing_m() * static_cast<double>(step)});
        }
    }
    const TileFrame& frame(size_t k) const { return frames_[k]; }
    /// The coarsest level among the drawn tiles around a global point; -1 where none is drawn.
    int coarsest_around(GlobalPoint p) const {
        int best = -1;
        for (int dz = -1; dz <= 0; ++dz)
            for (int dx = -1; dx <= 0; ++dx) best = std::max(best, level_at(p.gx + dx, p.gz + dz));
        return best;
    }

private:
    // The level of the drawn tile containing level-0 sample cell (cx, cz); -1 if none.
    int level_at(int64_t cx, int64_t cz) const {
        const int64_t tx = FieldMap::floor_div(cx, n1_), tz = FieldMap::floor_div(cz, n1_);
        for (int level = 0; level <= kMaxLevel; ++level)
            if (index_.count({level, TileKey::floor_shift(tx, level), TileKey::floor_shift(tz, level)})) return level;
        return -1;
    }
    int64_t n1_;
    std::map<TileKey, size_t> index_;
    std::vector<TileFrame> frames_;
};

// The heights finer tiles put on coarser tiles' edges, by global point.
using Lowered = std::map<GlobalPoint, float>;

// Pass 1 for one tile: its border vertices that a tile one level coarser touches take their
// coarse heights (in `m`, a copy of its terrain, when it is a target), and every such height is
// remembered for pass 2. Vertices touched by a tile two or more levels coarser are counted.
void lower_onto_coarser(const DrawnSet& set, size_t k, bool target, TileMesh& m, Lowered& lowered, StitchReport& rep) {
    const TileFrame& f = set.frame(k);
    const TileMesh& src = f.tile->terrain;
    const uint32_t nb = src.border_vertex_count;
    if (target) m = src;
    std::vector<uint8_t> moved(target ? m.positions.size() : 0, 0);
    bool any = false;
    for (uint32_t b = 0; b < nb && b < src.border_coarse_heights.size(); ++b) {
        const GlobalPoint g = f.global(b);
        const int c = set.coarsest_around(g);
        if (c <= f.level) continue;
        if (c > f.level + 1) {
            rep.unbalanced += target;
            continue;
        }
        lowered[g] = src.border_coarse_heights[b];
        if (target && m.positions[b].y != m.border_coarse_heights[b]) {
            m.positions[b].y = m.border_coarse_heights[b];
            moved[b] = 1;
            any = true;
            ++rep.vertices_lowered;
        }
    }
    if (!any) return;
    for (size_t t = 0; t < m.triangle_count(); ++t) {
        const uint32_t a = m.indices[3 * t], b = m.indices[3 * t + 1], c = m.indices[3 * t + 2];
        if (moved[a] || moved[b] || moved[c]) m.face_normals[t] = face_normal(m.positions[a], m.positions[b], m.positions[c]);
    }
}

// The lowered points by line: (gz, gx) for rows and (gx, gz) for columns, so that the points on
// one axis-aligned line are contiguous.
struct LineIndex {
    std::map<std::pair<int64_t, int64_t>, float> by_row, by_col;
    explicit LineIndex(const Lowered& lowered) {
        for (const auto& [g, h] : lowered) by_row[{g.gz, g.gx}] = h, by_col[{g.gx, g.gz}] = h;
    }
};

// New vertices per split border edge, keyed by (triangle, first corner of the edge in the
// triangle's order), in order from that corner.
using Splits = std::map<std::pair<size_t, uint32_t>, std::vector<uint32_t>>;

// Pass 2 for one coarser tile: the points lowered onto its edges that lie strictly between two
// consecutive border vertices of its own become new vertices of `m`, listed per border triangle.
Splits gain_finer_vertices(const WorldParams& params, const TileFrame& f, const LineIndex& lines, TileMesh& m, StitchReport& rep) {
    Splits splits;
    const uint32_t nb = m.border_vertex_count;
    const int64_t extent = f.n1 * f.step;
    std::vector<GlobalPoint> chain(nb);
    for (uint32_t b = 0; b < nb; ++b) chain[b] = f.global(b);
    // The triangle holding each border edge (chain b → b+1).
    std::map<std::pair<uint32_t, uint32_t>, size_t> edge_triangle;
    for (size_t t = 0; t < m.triangle_count(); ++t)
        for (int e = 0; e < 3; ++e) {
            const uint32_t u = m.indices[3 * t + e], w = m.indices[3 * t + (e + 1) % 3];
            if (u < nb && w < nb) edge_triangle[{std::min(u, w), std::max(u, w)}] = t;
        }
    for (uint32_t b = 0; b < nb; ++b) {
        const uint32_t b2 = (b + 1) % nb;
        const GlobalPoint p = chain[b], q = chain[b2];
        const bool along_x = p.gz == q.gz;
        const int64_t line = along_x ? p.gz : p.gx;
        const int64_t pa = along_x ? p.gx : p.gz, qa = along_x ? q.gx : q.gz;
        const int64_t lo = std::min(pa, qa), hi = std::max(pa, qa);
        if (hi - lo < 2) continue;
        const auto& points = along_x ? lines.by_row : lines.by_col;
        std::vector<std::pair<int64_t, float>> inside;
        for (auto it = points.upper_bound({line, lo}); it != points.end() && it->first.first == line && it->first.second < hi; ++it)
            inside.push_back({it->first.second, it->second});
        if (inside.empty()) continue;
        const auto et = edge_triangle.find({std::min(b, b2), std::max(b, b2)});
        if (et == edge_triangle.end()) continue;
        const size_t t = et->second;
        // The edge's first corner in the triangle's own (counter-clockwise) order.
        const uint32_t* tri = &m.indices[3 * t];
        int e = 0;
        while (!((tri[e] == b && tri[(e + 1) % 3] == b2) || (tri[e] == b2 && tri[(e + 1) % 3] == b))) ++e;
        const uint32_t first = tri[e];
        const int64_t fa = first == b ? pa : qa;
        std::sort(inside.begin(), inside.end(),
                  [&](const auto& x, const auto& y) { return std::llabs(x.first - fa) < std::llabs(y.first - fa); });
        std::vector<uint32_t>& added = splits[{t, first}];
        const double spacing0 = params.sample_spacing_m();
        const double across = static_cast<double>(line - (along_x ? f.iz0 : f.ix0));
        const float fixed = across == static_cast<double>(extent) ? static_cast<float>(f.tile->size_m)
                                                                   : static_cast<float>(across * spacing0);
        for (const auto& [at, h] : inside) {
            const float along = static_cast<float>(static_cast<double>(at - (along_x ? f.ix0 : f.iz0)) * spacing0);
            added.push_back(static_cast<uint32_t>(m.positions.size()));
            m.positions.push_back(along_x ? glm::vec3(along, h, fixed) : glm::vec3(fixed, h, along));
            ++rep.vertices_inserted;
        }
    }
    return splits;
}

// Re-triangulates each split triangle. Its outline is the triangle with the new points on its
// sides. Points on one side only: a fan from the opposite corner. On two or three sides no
// corner sees every piece: a fan from a new vertex at the centroid (in the triangle's plane,
// inside it, so it touches no edge of another tile). The untouched triangles keep their order,
// the fans follow.
void split_triangles(const Splits& splits, TileMesh& m) {
    std::vector<uint8_t> replaced(m.triangle_count(), 0);
    std::vector<uint32_t> fan_indices;
    std::vector<glm::vec3> fan_normals;
    std::vector<glm::u8vec3> fan_colors;
    for (const auto& [key, unused] : splits) replaced[key.first] = 1;
    for (size_t t = 0; t < m.triangle_count(); ++t) {
        if (!replaced[t]) continue;
        const uint32_t tri[3] = {m.indices[3 * t], m.indices[3 * t + 1], m.indices[3 * t + 2]};
        std::vector<uint32_t> outline;
        int split_sides = 0, split_side = 0;
        for (int e = 0; e < 3; ++e) {
            outline.push_back(tri[e]);
            const auto it = splits.find({t, tri[e]});
            if (it == splits.end()) continue;
            outline.insert(outline.end(), it->second.begin(), it->second.end());
            ++split_sides;
            split_side = e;
        }
        const auto emit = [&](uint32_t a, uint32_t b, uint32_t c) {
            fan_indices.insert(fan_indices.end(), {a, b, c});
            fan_normals.push_back(m.face_normals[t]);
            fan_colors.push_back(m.face_colors[t]);
        };
        if (split_sides == 1) {
            const uint32_t apex = tri[(split_side + 2) % 3];
            const auto at = std::find(outline.begin(), outline.end(), apex) - outline.begin();
            const size_t n = outline.size();
            for (size_t s2 = 1; s2 + 1 < n; ++s2) emit(apex, outline[(at + s2) % n], outline[(at + s2 + 1) % n]);
        } else {
            const glm::vec3& a = m.positions[tri[0]];
            const glm::vec3& b = m.positions[tri[1]];
            const glm::vec3& c = m.positions[tri[2]];
            const uint32_t centre = static_cast<uint32_t>(m.positions.size());
            m.positions.emplace_back(static_cast<float>((static_cast<double>(a.x) + b.x + c.x) / 3.0),
                                     static_cast<float>((static_cast<double>(a.y) + b.y + c.y) / 3.0),
                                     static_cast<float>((static_cast<double>(a.z) + b.z + c.z) / 3.0));
            for (size_t s2 = 0; s2 < outline.size(); ++s2) emit(centre, outline[s2], outline[(s2 + 1) % outline.size()]);
        }
    }
    std::vector<uint32_t> indices;
    std::vector<glm::vec3> normals;
    std::vector<glm::u8vec3> colors;
    for (size_t t = 0; t < m.triangle_count(); ++t) {
        if (replaced[t]) continue;
        indices.insert(indices.end(), m.indices.begin() + 3 * t, m.indices.begin() + 3 * t + 3);
        normals.push_back(m.face_normals[t]);
        colors.push_back(m.face_colors[t]);
    }
    indices.insert(indices.end(), fan_indices.begin(), fan_indices.end());
    normals.insert(normals.end(), fan_normals.begin(), fan_normals.end());
    colors.insert(colors.end(), fan_colors.begin(), fan_colors.end());
    m.indices.swap(indices);
    m.face_normals.swap(normals);
    m.face_colors.swap(colors);
}

} // namespace

std::vector<TileMesh> stitch_terrain(const WorldParams& params, std::span<const Tile* const> tiles, StitchReport* report,
                                     std::span<const uint8_t> targets) {
    StitchReport rep;
    const DrawnSet set(params, tiles);
    const auto wanted = [&](size_t k) { return targets.empty() || targets[k] != 0; };
    std::vector<TileMesh> out(tiles.size());
    // Pass 1: each tile's own vertices onto coarser polylines.
    Lowered lowered;
    for (size_t k = 0; k < tiles.size(); ++k) lower_onto_coarser(set, k, wanted(k), out[k], lowered, rep);
    // Pass 2: each coarser tile gains the finer neighbours' vertices on its edges.
    const LineIndex lines(lowered);
    for (size_t k = 0; k < tiles.size(); ++k) {
        const TileFrame& f = set.frame(k);
        if (!wanted(k) || f.level == 0 || out[k].border_vertex_count == 0) continue;
        const Splits splits = gain_finer_vertices(params, f, lines, out[k], rep);
        if (!splits.empty()) split_triangles(splits, out[k]);
    }
    if (report) *report = rep;
    return out;
}

} // namespace patchwork
