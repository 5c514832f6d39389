#include "tile/fields.hpp"
#include "tile/grid_view.hpp"  // orient

#include <algorithm>
#include <cmath>

namespace patchwork {

namespace {

// p lies on segment [a, b], endpoints excluded.
bool inside_segment(glm::ivec2 p, glm::ivec2 a, glm::ivec2 b) {
    if (p == a || p == b || orient(a, b, p) != 0) return false;
    return std::min(a.x, b.x) <= p.x && p.x <= std::max(a.x, b.x) && std::min(a.y, b.y) <= p.y && p.y <= std::max(a.y, b.y);
}

// The segments share a point other than a common endpoint (or overlap).
bool conflict(const FieldSegment& s, const FieldSegment& t) {
    const bool shared = s.a == t.a || s.a == t.b || s.b == t.a || s.b == t.b;
    const int64_t o1 = orient(s.a, s.b, t.a), o2 = orient(s.a, s.b, t.b);
    const int64_t o3 = orient(t.a, t.b, s.a), o4 = orient(t.a, t.b, s.b);
    if (o1 == 0 && o2 == 0) {  // collinear: overlapping beyond one shared endpoint?
        return inside_segment(t.a, s.a, s.b) || inside_segment(t.b, s.a, s.b) || inside_segment(s.a, t.a, t.b) ||
               inside_segment(s.b, t.a, t.b) || (s.a == t.a && s.b == t.b) || (s.a == t.b && s.b == t.a);
    }
    if (shared) return false;
    if (inside_segment(t.a, s.a, s.b) || inside_segment(t.b, s.a, s.b) || inside_segment(s.a, t.a, t.b) ||
        inside_segment(s.b, t.a, t.b))
        return true;
    return ((o1 > 0) != (o2 > 0)) && ((o3 > 0) != (o4 > 0)) && o1 != 0 && o2 != 0 && o3 != 0 && o4 != 0;
}

using PolyVertex = FieldsScratch::PolyVertex;

// Clips `poly` to the Voronoi cell of c: the half-planes nearer c's seed than each seed in the
// 5×5 cells around it. `local(f)` gives a seed in the polygon's frame. Edges made by a
// bisector are labelled with the index of its field in `neighbours`.
template <class Local>
void clip_cell(FieldId c, Local&& local, FieldsScratch& scratch) {
    std::vector<PolyVertex>& poly = scratch.poly;
    std::vector<PolyVertex>& next = scratch.next;
    std::vector<FieldId>& neighbours = scratch.neighbours;
    const auto [sx, sz] = local(c);
    neighbours.clear();
    for (int64_t dz = -2; dz <= 2 && !poly.empty(); ++dz)
        for (int64_t dx = -2; dx <= 2 && !poly.empty(); ++dx) {
            if (dx == 0 && dz == 0) continue;
            const FieldId d{c.cx + dx, c.cz + dz};
            const auto [tx, tz] = local(d);
            // Keep p with 2 p·(t - s) <= |t|² - |s|²: nearer c's seed than d's.
            const double nx = 2.0 * (tx - sx), nz = 2.0 * (tz - sz), rhs = tx * tx + tz * tz - sx * sx - sz * sz;
            const auto side = [&](const PolyVertex& v) { return nx * v.x + nz * v.z - rhs; };
            const int label = static_cast<int>(neighbours.size());
            neighbours.push_back(d);
            next.clear();
            for (size_t i = 0; i < poly.size(); ++i) {
                const PolyVertex& p = poly[i];
                const PolyVertex& q = poly[(i + 1) % poly.size()];
                const double fp = side(p), fq = side(q);
                if (fp <= 0) next.push_back(p);
                if ((fp <= 0) != (fq <= 0)) {
                    const double t = fp / (fp - fq);
                    // Leaving the kept side, the edge from the new vertex runs along the
                    // bisector; entering it, the new vertex continues p's edge.
                    next.push_back({p.x + t * (q.x - p.x), p.z + t * (q.z - p.z), fp <= 0 ? label : p.label});
                }
            }
            poly.swap(next);
        }
}

} // namespace

void TileFields::reset(const FieldMap& map, int64_t cx0, int64_t cz0, int64_t cx1, int64_t cz1, const TileFields* known) {
    if (known == this || (known && known->map_ != &map)) known = nullptr;  // nothing to copy from
    map_ = &map;
    cx0_ = cx0, cz0_ = cz0, w_ = cx1 - cx0 + 1, h_ = cz1 - cz0 + 1;
    seeds_.resize(static_cast<size_t>(w_ * h_));
    farmland_.assign(seeds_.size(), -1);
    for (int64_t z = 0; z < h_; ++z)
        for (int64_t x = 0; x < w_; ++x) {
            const FieldId f{cx0 + x, cz0 + z};
            const size_t k = static_cast<size_t>(z * w_ + x);
            const int64_t at = known ? known->index(f) : -1;
            if (at < 0) {
                seeds_[k] = map.seed(f);
                continue;
            }
            seeds_[k] = known->seeds_[static_cast<size_t>(at)];
            farmland_[k] = known->farmland_[static_cast<size_t>(at)];
        }
}

int64_t TileFields::index(FieldId f) const {
    const int64_t x = f.cx - cx0_, z = f.cz - cz0_;
    return (x < 0 || z < 0 || x >= w_ || z >= h_) ? -1 : z * w_ + x;
}

SamplePos TileFields::seed(const FieldMap& map, FieldId f) {
    const int64_t k = &map == map_ ? index(f) : -1;
    return k < 0 ? map.seed(f) : seeds_[static_cast<size_t>(k)];
}

FieldId TileFields::field_at(const FieldMap& map, const SamplePos& p) {
    return map.nearest(p, [&](FieldId f) { return seed(map, f); });
}

void voronoi_cell(const FieldMap& map, TileFields& cache, FieldId c, FieldsScratch& scratch, std::vector<VoronoiEdge>& out) {
    out.clear();
    const int64_t cs = map.cell_samples();
    const int64_t ox = c.cx * cs, oz = c.cz * cs;
    const auto local = [&](FieldId f) {
        const SamplePos s = cache.seed(map, f);
        return std::pair(static_cast<double>(s.ix - ox) + s.fx, static_cast<double>(s.iz - oz) + s.fz);
    };
    // The cell lies within its 3×3 grid cells (seeds stay in the middle half of their cells).
    const double lo = -static_cast<double>(cs), hi = 2.0 * static_cast<double>(cs);
    // The caller's buffers, reused: scatter asks for dozens of cells a tile.
    const std::vector<PolyVertex>& poly = scratch.poly;
    const std::vector<FieldId>& neighbours = scratch.neighbours;
    scratch.poly.assign({{lo, lo, -1}, {hi, lo, -1}, {hi, hi, -1}, {lo, hi, -1}});
    clip_cell(c, local, scratch);
    for (size_t i = 0; i < poly.size(); ++i) {
        const PolyVertex& p = poly[i];
        const PolyVertex& q = poly[(i + 1) % poly.size()];
        if (p.label >= 0) out.push_back({p.x, p.z, q.x, q.z, neighbours[static_cast<size_t>(p.label)]});
    }
}

bool TileFields::is_farmland(const FieldMap& map, FieldId f) {
    const int64_t k = &map == map_ ? index(f) : -1;
    if (k < 0) return map.is_farmland(f);
    int8_t& v = farmland_[static_cast<size_t>(k)];
    if (v < 0) v = map.is_farmland(f) ? 1 : 0;
    return v == 1;
}

void edge_crossings(const FieldMap& map, TileFields& cache, int64_t start, int64_t line, bool along_x, int n,
                    int64_t step, std::vector<FieldCrossing>& out) {
    out.clear();
    if (!crisp_fields(map, step)) return;
    const auto at = [&](int64_t k) {
        return along_x ? cache.field_at(map, {start + k * step, line, 0.0, 0.0})
                       : cache.field_at(map, {line, start + k * step, 0.0, 0.0});
    };
    // Coordinates in the edge's own samples: dividing by a power of two is exact.
    const double inv_step = 1.0 / static_cast<double>(step);
    FieldId prev = at(0);
    for (int k = 1; k < n; ++k) {
        const FieldId cur = at(k);
        if (cur == prev) continue;
        if (cache.is_farmland(map, prev) || cache.is_farmland(map, cur)) {
            // Where the bisector of the two seeds meets the line, in samples from `start`:
            // |t - a|² + a⊥² = |t - b|² + b⊥² with coordinates relative to (start, line).
            const SamplePos sa = cache.seed(map, prev), sb = cache.seed(map, cur);
            const auto along = [&](const SamplePos& s) {
                return (along_x ? static_cast<double>(s.ix - start) + s.fx : static_cast<double>(s.iz - start) + s.fz) * inv_step;
            };
            const auto across = [&](const SamplePos& s) {
                return (along_x ? static_cast<double>(s.iz - line) + s.fz : static_cast<double>(s.ix - line) + s.fx) * inv_step;
            };
            const double a = along(sa), ap = across(sa), b = along(sb), bp = across(sb);
            double t = k - 0.5;
            if (a != b) t = (b * b + bp * bp - a * a - ap * ap) / (2.0 * (b - a));
            const int r = static_cast<int>(std::clamp(std::floor(t + 0.5), static_cast<double>(k - 1), static_cast<double>(k)));
            out.push_back({r, prev, cur});
        }
        prev = cur;
    }
}

void build_tile_fields(BuildContext& ctx, const FieldMap& map, const HeightGrid& g, FieldsScratch& scratch, TileFields& out) {
    ScopedStageTimer timer(ctx, Stage::Fields);
    const int n = g.samples;
    const int64_t step = g.step;
    for (auto& c : out.crossings) c.clear();
    out.segments.clear();
    // The cells whose Voronoi cell can reach the tile, and their neighbours.
    const int64_t cs = map.cell_samples();
    const int64_t last = (n - 1) * step;  // global samples from the first to the last sample
    const int64_t cx0 = FieldMap::floor_div(g.ix0, cs) - 1, cx1 = FieldMap::floor_div(g.ix0 + last, cs) + 1;
    const int64_t cz0 = FieldMap::floor_div(g.iz0, cs) - 1, cz1 = FieldMap::floor_div(g.iz0 + last, cs) + 1;
    if (!crisp_fields(map, step)) {
        // Fields smaller than the tile's samples: painting asks for the fields at four points
        // of each triangle, nine seeds each (a 4,000-triangle tile asks for ~150k). Where the
        // tile has at most 8,192 cells their seeds are hashed once here: levels 4 and 5 of the
        // default world, whose fields and shade stages took 0.46 and 0.50 ms without and 0.34
        // and 0.42 ms with the cache. Beyond that, setting up the cache costs more than it
        // saves (level 6, 27,000 cells: 0.78 against 0.53 ms), and painting asks the map.
        constexpr int64_t kMaxCachedCells = int64_t{1} << 13;
        if ((cx1 - cx0 + 1) * (cz1 - cz0 + 1) <= kMaxCachedCells) out.reset(map, cx0, cz0, cx1, cz1);
        else out.reset(map, 0, 0, -1, -1);
        return;
    }
    out.reset(map, cx0 - 2, cz0 - 2, cx1 + 2, cz1 + 2);

    edge_crossings(map, out, g.ix0, g.iz0, true, n, step, out.crossings[kBottom]);
    edge_crossings(map, out, g.iz0, g.ix0 + last, false, n, step, out.crossings[kRight]);
    edge_crossings(map, out, g.ix0, g.iz0 + last, true, n, step, out.crossings[kTop]);
    edge_crossings(map, out, g.iz0, g.ix0, false, n, step, out.crossings[kLeft]);

    const double lim = n - 1;
    const double inv_step = 1.0 / static_cast<double>(step);  // exact: a power of two
    const auto local = [&](FieldId f) {
        const SamplePos s = out.seed(map, f);
        return std::pair((static_cast<double>(s.ix - g.ix0) + s.fx) * inv_step,
                         (static_cast<double>(s.iz - g.iz0) + s.fz) * inv_step);
    };

    // The caller's buffers, reused from tile to tile (DESIGN.md §4).
    const std::vector<PolyVertex>& poly = scratch.poly;
    const std::vector<FieldId>& neighbours = scratch.neighbours;
    for (int64_t cz = cz0; cz <= cz1; ++cz)
        for (int64_t cx = cx0; cx <= cx1; ++cx) {
            const FieldId c{cx, cz};
            scratch.poly.assign({{0, 0, -1 - kBottom}, {lim, 0, -1 - kRight}, {lim, lim, -1 - kTop}, {0, lim, -1 - kLeft}});
            clip_cell(c, local, scratch);
            if (poly.size() < 3) continue;
            for (size_t i = 0; i < poly.size(); ++i) {
                const PolyVertex& p = poly[i];
                const PolyVertex& q = poly[(i + 1) % poly.size()];
                if (p.label < 0) continue;
                const FieldId d = neighbours[static_cast<size_t>(p.label)];
                if (!(c < d)) continue;  // each boundary once, from its smaller field
                if (!out.is_farmland(map, c) && !out.is_farmland(map, d)) continue;
                // An end on the border is the side's crossing for {c, d}; an end inside is
                // rounded to the nearest sample, off the border.
                bool ok = true;
                const auto end = [&](const PolyVertex& v) {
                    const double eps = 1e-7 * lim;
                    int side = -1;
                    if (v.z <= eps) side = kBottom;
                    else if (v.x >= lim - eps) side = kRight;
                    else if (v.z >= lim - eps) side = kTop;
                    else if (v.x <= eps) side = kLeft;
                    if (side < 0) {
                        const auto r = [&](double u) { return std::clamp(static_cast<int>(std::floor(u + 0.5)), 1, n - 2); };
                        return glm::ivec2(r(v.x), r(v.z));
                    }
                    for (const FieldCrossing& x : out.crossings[side])
                        if ((x.a == c && x.b == d) || (x.a == d && x.b == c)) {
                            switch (side) {
                            case kBottom: return glm::ivec2(x.k, 0);
                            case kRight: return glm::ivec2(n - 1, x.k);
                            case kTop: return glm::ivec2(x.k, n - 1);
                            default: return glm::ivec2(0, x.k);
                            }
                        }
                    ok = false;
                    return glm::ivec2(0, 0);
                };
                const FieldSegment s{end(p), end(q)};
                if (ok && s.a != s.b) out.segments.push_back(s);
            }
        }

    // Rounding can make segments touch where the diagram's edges did not: drop such segments,
    // later ones first, and any that would lie along the border or pass through a vertex.
    std::vector<glm::ivec2>& points = scratch.points;
    points.clear();
    for (int side = 0; side < 4; ++side)
        for (const FieldCrossing& x : out.crossings[side])
            points.push_back(side == kBottom ? glm::ivec2(x.k, 0)
                             : side == kRight ? glm::ivec2(n - 1, x.k)
                             : side == kTop  ? glm::ivec2(x.k, n - 1)
                                             : glm::ivec2(0, x.k));
    for (const FieldSegment& s : out.segments) points.push_back(s.a), points.push_back(s.b);
    const auto along_border = [&](const FieldSegment& s) {
        return (s.a.y == 0 && s.b.y == 0) || (s.a.x == n - 1 && s.b.x == n - 1) || (s.a.y == n - 1 && s.b.y == n - 1) ||
               (s.a.x == 0 && s.b.x == 0);
    };
    std::vector<FieldSegment>& kept = scratch.kept;
    kept.clear();
    for (const FieldSegment& s : out.segments) {
        bool bad = along_border(s);
        for (const glm::ivec2& p : points) bad = bad || inside_segment(p, s.a, s.b);
        for (const FieldSegment& t : kept) bad = bad || conflict(s, t);
        if (!bad) kept.push_back(s);
    }
    out.segments.swap(kept);
}

uint32_t paint_fields(BuildContext& ctx, const FieldMap& map, const HeightGrid& g, TileFields& fields, FieldsScratch& scratch,
                      TileMesh& mesh) {
    ScopedStageTimer timer(ctx, Stage::Shade);
    // Tile-local metres to global samples: local / level spacing gives this grid's samples,
    // times step the global ones.
    const double inv = static_cast<double>(g.step) / g.spacing_m;
    const bool crisp = crisp_fields(map, g.step);
    const double water_level = map.water_level_m();
    const auto field_at = [&](double x, double z) {
        const double xs = x * inv, zs = z * inv;
        const double fx = std::floor(xs), fz = std::floor(zs);
        return fields.field_at(map, {g.ix0 + static_cast<int64_t>(fx), g.iz0 + static_cast<int64_t>(fz), xs - fx, zs - fz});
    };
    std::vector<FieldId>& painted = scratch.painted;
    painted.clear();
    for (size_t t = 0; t < mesh.triangle_count(); ++t) {
        const glm::vec3& a = mesh.positions[mesh.indices[3 * t]];
        const glm::vec3& b = mesh.positions[mesh.indices[3 * t + 1]];
        const glm::vec3& c = mesh.positions[mesh.indices[3 * t + 2]];
        const glm::vec3& nrm = mesh.face_normals[t];
        const double y = (static_cast<double>(a.y) + b.y + c.y) / 3.0;
        const double ny = nrm.y;
        if (!(ny > 0.0)) continue;
        const double cx = (static_cast<double>(a.x) + b.x + c.x) / 3.0;
        const double cz = (static_cast<double>(a.z) + b.z + c.z) / 3.0;
        if (crisp) {
            // The farmland rule belongs to the field (its seed's ground), so a field is one
            // colour out to its constrained boundary: no wedges of grass where a triangle inside
            // it is steeper or higher than the rule. Only ground under the water stays unpainted.
            if (y < water_level) continue;
            const FieldId f = field_at(cx, cz);
            if (!fields.is_farmland(map, f)) continue;
            mesh.face_colors[t] = map.crop_color(f);
            painted.push_back(f);
            continue;
        }
        // Fields smaller than the triangle: the mean crop colour under it, where the triangle
        // itself passes the farmland test (asking each field's seed, five heights, would cost
        // more than the rest of the tile, for fields a pixel across).
        const double gradient2 = (static_cast<double>(nrm.x) * nrm.x + static_cast<double>(nrm.z) * nrm.z) / (ny * ny);
        if (!map.farmable(y, gradient2)) continue;
        const glm::vec3* corners[3] = {&a, &b, &c};
        double sum[3] = {0.0, 0.0, 0.0};
        int count = 0;
        for (int k = 0; k < 4; ++k) {
            const double px = k == 0 ? cx : 0.5 * (cx + corners[k - 1]->x);
            const double pz = k == 0 ? cz : 0.5 * (cz + corners[k - 1]->z);
            const FieldId f = field_at(px, pz);
            const glm::u8vec3 col = map.crop_color(f);
            sum[0] += col.r, sum[1] += col.g, sum[2] += col.b;
            ++count;
            painted.push_back(f);
        }
        if (count == 0) continue;
        const auto mean = [&](double v) { return static_cast<uint8_t>(std::floor(v / count + 0.5)); };
        mesh.face_colors[t] = glm::u8vec3(mean(sum[0]), mean(sum[1]), mean(sum[2]));
    }
    std::sort(painted.begin(), painted.end());
    return static_cast<uint32_t>(std::unique(painted.begin(), painted.end()) - painted.begin());
}

} // namespace patchwork
