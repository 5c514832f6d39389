#include "tile/scatter.hpp"

#include "core/det_math.hpp"
#include "patchwork/hash.hpp"
#include "tile/placement_rules.hpp"

#include <algorithm>
#include <cmath>

namespace patchwork {

const char* model_name(ModelKind kind) {
    static const char* const kNames[] = {"hedgerow_tree", "round_tree", "conifer", "sheep", "cloud"};
    return kind < ModelKind::Count ? kNames[static_cast<int>(kind)] : "?";
}

namespace {

constexpr double kTwoPi = 6.28318530717958647692;

// A position given as an origin (global samples) plus an offset (samples, small): split into
// the exact integer + fraction form.
SamplePos at_offset(int64_t ox, int64_t oz, double dx, double dz) {
    const double fx = std::floor(dx), fz = std::floor(dz);
    return {ox + static_cast<int64_t>(fx), oz + static_cast<int64_t>(fz), dx - fx, dz - fz};
}

// Height and face normal of the tile mesh at a point, through a 16×16 bucket grid of its
// triangles (each bucket lists the triangles whose bounding box touches it).
class MeshSurface {
public:
    MeshSurface(const TileMesh& m, double size, ScatterScratch& buffers)
        : m_(m), inv_(kBuckets / size), start_(buffers.bucket_start), triangles_(buffers.bucket_triangles) {
        // Two passes over the triangles: count per bucket, then fill.
        start_.assign(kBuckets * kBuckets + 1, 0);
        for_each_bucket([&](size_t b, uint32_t) { ++start_[b + 1]; });
        for (size_t b = 0; b < kBuckets * kBuckets; ++b) start_[b + 1] += start_[b];
        triangles_.resize(start_.back());
        for_each_bucket([&](size_t b, uint32_t t) { triangles_[start_[b]++] = t; });
        // Each start now holds the next bucket's start: shift back by one bucket.
        for (size_t b = kBuckets * kBuckets; b > 0; --b) start_[b] = start_[b - 1];
        start_[0] = 0;
    }
    // False only outside the mesh.
    bool at(double x, double z, double& y, glm::vec3& normal) const {
        const size_t b = static_cast<size_t>(cell(z) * kBuckets + cell(x));
        for (uint32_t k = start_[b]; k < start_[b + 1]; ++k) {
            const uint32_t t = triangles_[k];
            const glm::vec3 &a = m_.positions[m_.indices[3 * t]], &b = m_.positions[m_.indices[3 * t + 1]], &c = m_.positions[m_.indices[3 * t + 2]];
            const double d = (static_cast<double>(b.x) - a.x) * (c.z - a.z) - (static_cast<double>(b.z) - a.z) * (c.x - a.x);
            if (d == 0.0) continue;
            const double wb = ((x - a.x) * (c.z - a.z) - (z - a.z) * (c.x - a.x)) / d;
            const double wc = ((b.x - a.x) * (z - a.z) - (b.z - a.z) * (x - a.x)) / d;
            const double wa = 1.0 - wb - wc;
            if (wa < -1e-9 || wb < -1e-9 || wc < -1e-9) continue;
            y = wa * a.y + wb * b.y + wc * c.y;
            normal = m_.face_normals[t];
            return true;
        }
        return false;
    }

private:
    static constexpr int kBuckets = 16;
    int cell(double v) const { return std::clamp(static_cast<int>(v * inv_), 0, kBuckets - 1); }
    // Calls f(bucket, triangle) for each bucket each triangle's bounding box touches.
    template <class F>
    void for_each_bucket(F&& f) const {
        const TileMesh& m = m_;
        for (uint32_t t = 0; t < m.triangle_count(); ++t) {
            const glm::vec3 &a = m.positions[m.indices[3 * t]], &b = m.positions[m.indices[3 * t + 1]], &c = m.positions[m.indices[3 * t + 2]];
            const int x0 = cell(std::min({a.x, b.x, c.x})), x1 = cell(std::max({a.x, b.x, c.x}));
            const int z0 = cell(std::min({a.z, b.z, c.z})), z1 = cell(std::max({a.z, b.z, c.z}));
            for (int z = z0; z <= z1; ++z)
                for (int x = x0; x <= x1; ++x) f(static_cast<size_t>(z * kBuckets + x), t);
        }
    }
    const TileMesh& m_;
    double inv_;
    std::vector<uint32_t>& start_;
    std::vector<uint32_t>& triangles_;
};

class Placer {
public:
    Placer(const Terrain& terrain, const FieldMap& map, const HeightGrid& g, TileFields& fields, const TileMesh& surface,
           FieldsScratch& cells, ScatterScratch& buffers)
        : terrain_(terrain), map_(map), g_(g), fields_(fields), surface_(surface, g.size_m, buffers), cells_(cells), b_(buffers),
          out_(buffers.placed), p_(terrain.params()), seed_(static_cast<uint64_t>(p_.seed)) {
        out_.clear();
    }

    void hedgerows();
    void trees();
    void sheep();
    void clouds();

private:
    bool owned(const SamplePos& s) const {
        const int64_t n1 = g_.samples - 1;
        return FieldMap::floor_div(s.ix, n1) == g_.key.x && FieldMap::floor_div(s.iz, n1) == g_.key.z;
    }
    glm::vec3 local(const SamplePos& s, double y) const {
        return {static_cast<float>((static_cast<double>(s.ix - g_.ix0) + s.fx) * g_.spacing_m), static_cast<float>(y),
                static_cast<float>((static_cast<double>(s.iz - g_.iz0) + s.fz) * g_.spacing_m)};
    }
    // An owned object on the drawn surface: its anchor at the mesh's height there.
    glm::vec3 on_surface(const SamplePos& s, glm::vec3* normal = nullptr) const {
        glm::vec3 p = local(s, 0.0), n(0, 1, 0);
        double y = 0.0;
        if (!surface_.at(p.x, p.z, y, n)) y = terrain_.height_at(s);  // cannot happen for owned anchors
        p.y = static_cast<float>(y);
        if (normal) *normal = n;
        return p;
    }
    // Height and squared gradient (rise over run) at a position, by central differences.
    std::pair<double, double> ground(const SamplePos& s) const {
        const Terrain::Cross h = terrain_.height_cross(s);
        const double inv = 1.0 / (2.0 * g_.spacing_m);
        const double gx = (h.x_plus - h.x_minus) * inv, gz = (h.z_plus - h.z_minus) * inv;
        return {h.centre, gx * gx + gz * gz};
    }
    double above_water(double h) const { return h - p_.water.level_m; }

    // The grid cells whose fields can touch this tile.
    void field_window(int64_t& cx0, int64_t& cz0, int64_t& cx1, int64_t& cz1) const {
        const int64_t cs = map_.cell_samples();
        cx0 = FieldMap::floor_div(g_.ix0, cs) - 1, cx1 = FieldMap::floor_div(g_.ix0 + g_.samples - 1, cs) + 1;
        cz0 = FieldMap::floor_div(g_.iz0, cs) - 1, cz1 = FieldMap::floor_div(g_.iz0 + g_.samples - 1, cs) + 1;
    }

    const Terrain& terrain_;
    const FieldMap& map_;
    const HeightGrid& g_;
    TileFields& fields_;
    MeshSurface surface_;
    FieldsScratch& cells_;
    ScatterScratch& b_;
    std::vector<Instance>& out_;  // b_.placed
    const WorldParams& p_;
    uint64_t seed_;
};

void Placer::hedgerows() {
    const PlacementRules::Hedgerow& rule = kPlacementRules.hedgerow;
    using D = PlacementRules::Hedgerow;
    int64_t cx0, cz0, cx1, cz1;
    field_window(cx0, cz0, cx1, cz1);
    const double spacing = p_.objects.hedgerow_spacing_m / g_.spacing_m;  // in samples
    const int64_t cs = map_.cell_samples();
    for (int64_t cz = cz0; cz <= cz1; ++cz)
        for (int64_t cx = cx0; cx <= cx1; ++cx) {
            const FieldId c{cx, cz};
            voronoi_cell(map_, fields_, c, cells_, b_.edges);
            for (const VoronoiEdge& e : b_.edges) {
                if (!(c < e.other)) continue;  // each boundary once, from its smaller field
                if (!fields_.is_farmland(map_, c) && !fields_.is_farmland(map_, e.other)) continue;
                const double dx = e.x1 - e.x0, dz = e.z1 - e.z0;
                const double len = std::sqrt(dx * dx + dz * dz);
                const int64_t count = static_cast<int64_t>(std::floor(len / spacing));
                const uint64_t edge_key = hash_coords(seed_, HashPurpose::Hedgerow, c.cx, c.cz,
                                                      static_cast<int64_t>(mix64(static_cast<uint64_t>(e.other.cx)) ^ static_cast<uint64_t>(e.other.cz)));
                for (int64_t k = 0; k < count; ++k) {
                    // A run of trees is a gate now and then. The gates' stream has bit 63 set, the
                    // trees' (edge_key + k) does not: the two never share a hash.
                    const uint64_t run = static_cast<uint64_t>(k / rule.gate_run_trees);
                    if (hash_to_unit(mix64(edge_key ^ (0x8000000000000000ull | run))) < p_.objects.gate_chance) continue;
                    const uint64_t h = mix64(edge_key + static_cast<uint64_t>(k));
                    const double u = draw(h, D::kAlong), v = draw(h, D::kAcross), w = draw(h, D::kYaw);
                    const double t = (static_cast<double>(k) + 0.5 + rule.jitter_along_slots * (u - 0.5)) / static_cast<double>(count);
                    const double side = rule.jitter_across_samples * (v - 0.5) / len;
                    const SamplePos s = at_offset(cx * cs, cz * cs, e.x0 + t * dx - side * dz, e.z0 + t * dz + side * dx);
                    if (!owned(s)) continue;
                    // Only the height matters here: height_at is ground()'s centre, the same
                    // bits, at 4 lattice corners an octave against the stencil's 9.
                    if (above_water(terrain_.height_at(s)) < p_.fields.shore_m * p_.scale.y) continue;
                    out_.push_back({ModelKind::HedgerowTree, on_surface(s), {0, 1, 0}, static_cast<float>(kTwoPi * w),
                                    static_cast<float>(rule.scale_min + rule.scale_spread * u)});
                }
            }
        }
}

void Placer::trees() {
    const PlacementRules::Trees& rule = kPlacementRules.trees;
    using D = PlacementRules::Trees;
    const int64_t tc = std::max<int64_t>(1, static_cast<int64_t>(std::floor(p_.objects.tree_cell_m / g_.spacing_m + 0.5)));
    const double wl = p_.objects.forest_wavelength_m / g_.spacing_m;
    if (b_.forest_seed != seed_ || b_.forest_wavelength != wl) {
        b_.forest = Fbm(seed_, HashPurpose::ForestMask, rule.forest_octaves, wl, wl, rule.forest_lacunarity, rule.forest_gain);
        b_.forest_seed = seed_;
        b_.forest_wavelength = wl;
    }
    const Fbm& forest = b_.forest;
    const int64_t n1 = g_.samples - 1;
    const int64_t x0 = FieldMap::floor_div(g_.ix0, tc), x1 = FieldMap::floor_div(g_.ix0 + n1, tc);
    const int64_t z0 = FieldMap::floor_div(g_.iz0, tc), z1 = FieldMap::floor_div(g_.iz0 + n1, tc);
    const double snow = p_.color.snow_line_m * p_.scale.y;
    for (int64_t z = z0; z <= z1; ++z)
        for (int64_t x = x0; x <= x1; ++x) {
            const uint64_t h = hash_coords(seed_, HashPurpose::ScatteredTree, x, z);
            const double u = draw(h, D::kX), v = draw(h, D::kZ), chance = draw(h, D::kChance);
            const SamplePos s = at_offset(x * tc, z * tc, u * static_cast<double>(tc), v * static_cast<double>(tc));
            if (!owned(s)) continue;
            const double mask = smoothstep(rule.mask_lo, rule.mask_hi, forest.at(s));
            if (!(chance < p_.objects.forest_density * mask)) continue;
            // Not in the fields (a farmland field is crop out to its boundary). Asked before the
            // ground, which costs ten times the field's look-up (five heights of both noise
            // fields); every test here is a pure function of the candidate, so their order
            // changes nothing but the cost.
            if (fields_.is_farmland(map_, fields_.field_at(map_, s))) continue;
            const auto [y, grad2] = ground(s);
            const double above = above_water(y);
            if (above < p_.fields.shore_m * p_.scale.y || above > snow || grad2 > rule.max_slope * rule.max_slope) continue;
            // Fewer on the mountains.
            if (above > rule.sparse_above_snow_line * snow && chance > rule.sparse_share * p_.objects.forest_density * mask) continue;
            const bool conifer = above > rule.conifer_above_snow_line * snow || draw(h, D::kKind) < rule.conifer_share;
            out_.push_back({conifer ? ModelKind::Conifer : ModelKind::RoundTree, on_surface(s), {0, 1, 0},
                            static_cast<float>(kTwoPi * draw(h, D::kYaw)),
                            static_cast<float>(rule.scale_min + rule.scale_spread * draw(h, D::kScale))});
        }
}

void Placer::sheep() {
    const PlacementRules::Flock& rule = kPlacementRules.flock;
    using D = PlacementRules::Flock;
    int64_t cx0, cz0, cx1, cz1;
    field_window(cx0, cz0, cx1, cz1);
    const double cs = static_cast<double>(map_.cell_samples());
    const double clearance = p_.objects.sheep_clearance_m / g_.spacing_m;
    const double min_d = p_.objects.sheep_spacing_m / g_.spacing_m;
    const double min2 = min_d * min_d;
    std::vector<std::pair<double, double>>& flock = b_.flock;
    for (int64_t cz = cz0; cz <= cz1; ++cz)
        for (int64_t cx = cx0; cx <= cx1; ++cx) {
            const FieldId f{cx, cz};
            if (map_.crop(f) != Crop::Pasture || !fields_.is_farmland(map_, f)) continue;
            const uint64_t fh = hash_coords(seed_, HashPurpose::Flock, cx, cz);
            const int64_t want = static_cast<int64_t>(hash_to_unit(fh) * static_cast<double>(p_.objects.sheep_per_pasture + 1));
            const SamplePos centre = map_.seed(f);
            flock.clear();
            // Offsets from the seed, in samples: the sum of two uniforms gives a loose flock
            // that thins out towards its edge.
            for (int64_t k = 0; k < rule.tries_per_sheep * want && static_cast<int64_t>(flock.size()) < want; ++k) {
                const uint64_t h = hash_coords(seed_, HashPurpose::Flock, cx, cz, k + 1);
                const double a = draw(h, D::kX0) + draw(h, D::kX1) - 1.0;
                const double b = draw(h, D::kZ0) + draw(h, D::kZ1) - 1.0;
                const double ox = centre.fx + rule.spread_cells * cs * a, oz = centre.fz + rule.spread_cells * cs * b;
                bool ok = true;
                for (const auto& [px, pz] : flock) ok = ok && (px - ox) * (px - ox) + (pz - oz) * (pz - oz) >= min2;
                if (!ok) continue;
                const SamplePos s = at_offset(centre.ix, centre.iz, ox, oz);
                if (!(fields_.field_at(map_, s) == f)) continue;
                // Clear of the boundary (and so of the hedgerow) in the four directions.
                bool inside = true;
                for (int d = 0; d < 4 && inside; ++d) {
                    const double ex = d == 0 ? clearance : d == 1 ? -clearance : 0.0, ez = d == 2 ? clearance : d == 3 ? -clearance : 0.0;
                    inside = fields_.field_at(map_, at_offset(centre.ix, centre.iz, ox + ex, oz + ez)) == f;
                }
                if (!inside) continue;
                const auto [y, grad2] = ground(s);
                if (!map_.farmable(y, grad2)) continue;
                flock.emplace_back(ox, oz);
                if (!owned(s)) continue;
                glm::vec3 up;
                const glm::vec3 at = on_surface(s, &up);
                out_.push_back({ModelKind::Sheep, at, up, static_cast<float>(kTwoPi * draw(h, D::kYaw)),
                                static_cast<float>(rule.scale_min + rule.scale_spread * draw(h, D::kScale))});
            }
        }
}

void Placer::clouds() {
    tile_clouds(p_, {g_.key.x, g_.key.z}, b_.clouds);
    for (const CloudAnchor& a : b_.clouds) out_.push_back({ModelKind::Cloud, a.position, {0, 1, 0}, a.yaw, a.scale, a.variant});
}

} // namespace

void tile_clouds(const WorldParams& p, TileCoord c, std::vector<CloudAnchor>& out) {
    out.clear();
    const uint64_t seed = static_cast<uint64_t>(p.seed);
    const int64_t n1 = p.tile.samples - 1;
    const int64_t ix0 = c.x * n1, iz0 = c.z * n1;
    const double spacing = p.sample_spacing_m();
    // A few candidates per tile, each kept with its share of the expected count; the anchor is
    // drawn inside the tile, so the tile owns it by construction.
    const PlacementRules::Clouds& rule = kPlacementRules.clouds;
    using D = PlacementRules::Clouds;
    const double keep = 1.0 / static_cast<double>(rule.candidates_per_tile) * p.objects.clouds_per_tile;
    for (int64_t k = 0; k < rule.candidates_per_tile; ++k) {
        const uint64_t h = hash_coords(seed, HashPurpose::Cloud, c.x, c.z, k);
        if (!(draw(h, D::kKeep) < keep)) continue;
        const SamplePos s = at_offset(ix0, iz0, draw(h, D::kX) * static_cast<double>(n1), draw(h, D::kZ) * static_cast<double>(n1));
        const double y = p.water.level_m + p.objects.cloud_height_m * (rule.height_min + rule.height_spread * draw(h, D::kHeight));
        const glm::vec3 at{static_cast<float>((static_cast<double>(s.ix - ix0) + s.fx) * spacing), static_cast<float>(y),
                           static_cast<float>((static_cast<double>(s.iz - iz0) + s.fz) * spacing)};
        out.push_back({at, static_cast<float>(kTwoPi * draw(h, D::kYaw)), static_cast<float>(rule.scale_min + rule.scale_spread * draw(h, D::kScale)),
                       static_cast<uint32_t>(draw_bits(h, D::kShape) >> 32) % kCloudShapes});
    }
}

void scatter(BuildContext& ctx, const Terrain& terrain, const FieldMap& map, const HeightGrid& grid, TileFields& fields,
             const TileMesh& surface, FieldsScratch& cells, ScatterScratch& buffers, Instances& out) {
    ScopedStageTimer timer(ctx, Stage::Scatter);
    Placer placer(terrain, map, grid, fields, surface, cells, buffers);
    placer.hedgerows();
    placer.trees();
    placer.sheep();
    placer.clouds();
    // Sorted by kind, placement order kept within a kind: a counting sort straight into the
    // output, which is allocated once at its size.
    const std::vector<Instance>& placed = buffers.placed;
    size_t start[static_cast<size_t>(ModelKind::Count) + 1] = {};
    for (const Instance& i : placed) ++start[static_cast<size_t>(i.kind) + 1];
    for (size_t k = 1; k <= static_cast<size_t>(ModelKind::Count); ++k) start[k] += start[k - 1];
    out.items.resize(placed.size());
    for (const Instance& i : placed) out.items[start[static_cast<size_t>(i.kind)]++] = i;
}

} // namespace patchwork
