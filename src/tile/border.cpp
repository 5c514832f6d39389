#include "tile/border.hpp"

#include "tile/border_chain.hpp"
#include "tile/greedy_mesher.hpp"
#include "patchwork/hash.hpp"

#include <algorithm>
#include <cmath>

namespace patchwork {

void select_edge_samples(const WorldParams& params, std::span<const float> profile, int64_t start, int64_t line,
                         bool along_x, int level, SamplingScratch& s, std::vector<int>& out) {
    const int n = static_cast<int>(profile.size());
    const int m = n - 2;  // samples strictly inside the edge
    const int64_t step = int64_t{1} << level;
    out.clear();
    out.push_back(0);
    if (m > 0) {
        // The 1-D analogue of the interior's normal change: 1 - cos of the angle between the
        // two profile segments meeting at the sample.
        const double sp = params.sample_spacing_m() * static_cast<double>(step);
        s.change.resize(static_cast<size_t>(m));
        s.key.resize(static_cast<size_t>(m));
        const uint64_t seed = static_cast<uint64_t>(params.seed);
        for (int k = 1; k <= m; ++k) {
            const double a = static_cast<double>(profile[k]) - profile[k - 1];
            const double b = static_cast<double>(profile[k + 1]) - profile[k];
            const double cosang = (sp * sp + a * b) / (std::sqrt(sp * sp + a * a) * std::sqrt(sp * sp + b * b));
            s.change[k - 1] = static_cast<float>(1.0 - cosang);
            s.key[k - 1] = hash_coords(seed, HashPurpose::EdgeSample, start + k * step, line, (along_x ? 1 : 2) + 4 * level);
        }
        // An edge gets the 1-D share of the area density: the mean vertex spacing of the
        // interior is 1/sqrt(density) samples, so the edge keeps its length times sqrt(density).
        const double want = static_cast<double>(n - 1) * std::sqrt(params.sampling.density) - 1.0;
        const size_t budget = want > 0.0 ? static_cast<size_t>(std::floor(want + 0.5)) : 0;
        paper_sample(s.change, s.key, budget, params.sampling, s);
        for (uint32_t k : s.chosen) out.push_back(static_cast<int>(k) + 1);
    }
    out.push_back(n - 1);
}

namespace {

// Global samples spanned by one edge of `level`: (N-1)·2^level.
int64_t edge_length(const WorldParams& p, int level) { return (p.tile.samples - 1) << level; }

int64_t floor_mod(int64_t a, int64_t b) {
    const int64_t r = a % b;
    return r < 0 ? r + b : r;
}

// Whether the edge's line is also a line of level + 1 (so a coarser tile can lie across it).
bool on_coarser_line(const WorldParams& p, int level, int64_t line) {
    return level < kMaxLevel && floor_mod(line, edge_length(p, level + 1)) == 0;
}

// The height at position k of the polyline through (positions, heights); k within its range.
// Exact at the polyline's own vertices, so a vertex both edges have keeps its bits.
float polyline_height(const EdgeVertices& e, double k) {
    const auto it = std::lower_bound(e.positions.begin(), e.positions.end(), k, [](int p, double v) { return p < v; });
    const size_t b = static_cast<size_t>(it - e.positions.begin());
    if (b < e.positions.size() && e.positions[b] == k) return e.heights[b];
    const size_t a = b - 1;
    const double t = (k - e.positions[a]) / static_cast<double>(e.positions[b] - e.positions[a]);
    return static_cast<float>(e.heights[a] + (static_cast<double>(e.heights[b]) - e.heights[a]) * t);
}

// The coarser edge containing a level-`level` edge on a coarser line: its start (a global
// sample index) and the fine edge's start relative to it, in fine samples (0 or N-1).
struct CoarserEdge {
    int64_t start;
    int64_t offset;  // fine-edge start minus coarse-edge start, in fine samples
};
CoarserEdge coarser_edge(const WorldParams& p, int level, int64_t start) {
    const int64_t len = edge_length(p, level + 1);
    const int64_t cstart = start - floor_mod(start, len);
    return {cstart, (start - cstart) >> level};
}

} // namespace

const EdgeVertices* CoarserEdgeCache::find(uint64_t terrain, int level, int64_t start, int64_t line, bool along_x) {
    for (Entry& e : entries_)
        if (e.terrain == terrain && e.start == start && e.line == line && e.level == level && e.along_x == along_x) {
            e.used = ++clock_;
            return &e.edge;
        }
    return nullptr;
}

void CoarserEdgeCache::store(uint64_t terrain, int level, int64_t start, int64_t line, bool along_x, const EdgeVertices& edge) {
    Entry* slot = nullptr;
    if (entries_.size() < kCapacity) {
        if (entries_.empty()) entries_.reserve(kCapacity);
        slot = &entries_.emplace_back();
    } else {
        slot = &entries_.front();
        for (Entry& e : entries_)
            if (e.used < slot->used) slot = &e;
    }
    slot->terrain = terrain, slot->start = start, slot->line = line, slot->level = level, slot->along_x = along_x;
    slot->used = ++clock_;
    slot->edge = edge;  // copy-assigned: a slot reused keeps its vectors' memory
}

void CoarserEdgeCache::clear() {
    for (Entry& e : entries_) e.terrain = 0, e.used = 0;  // no terrain has id 0
}

void edge_vertices(const Terrain& terrain, const FieldMap& map, const TileFields& fields, int level, int64_t start,
                   int64_t line, bool along_x, const std::vector<FieldCrossing>* crossings, BorderScratch& s,
                   EdgeVertices& out, EdgeVertices* coarser, std::span<const float> profile) {
    const WorldParams& params = terrain.params();
    const int n = static_cast<int>(params.tile.samples);

    // Forced points: the coarser edge's vertices on this stretch, then the field crossings.
    // The coarser edge comes first: its recursion uses the same scratch buffers and is done
    // with them before this call fills them.
    const bool on_coarser = on_coarser_line(params, level, line);
    CoarserEdge c{};
    if (on_coarser) {
        c = coarser_edge(params, level, start);
        if (!coarser) {
            // One per level, in a deque: growing it keeps the outer calls' edges in place.
            if (s.coarser_edges.size() <= static_cast<size_t>(level + 1)) s.coarser_edges.resize(static_cast<size_t>(level + 2));
            coarser = &s.coarser_edges[static_cast<size_t>(level + 1)];
        }
        // A pure function of its name: taken from the tiles built before where it can be.
        if (const EdgeVertices* held = s.coarser_cache.find(terrain.instance_id(), level + 1, c.start, line, along_x)) {
            *coarser = *held;  // a copy: select_border rescales its coarser sides' positions
        } else {
            edge_vertices(terrain, map, fields, level + 1, c.start, line, along_x, nullptr, s, *coarser);
            s.coarser_cache.store(terrain.instance_id(), level + 1, c.start, line, along_x, *coarser);
        }
    }
    std::vector<int>& forced = s.forced;
    forced.clear();
    if (on_coarser)
        for (int k : coarser->positions) {
            const int64_t fine = 2 * static_cast<int64_t>(k) - c.offset;
            if (fine >= 0 && fine <= n - 1) forced.push_back(static_cast<int>(fine));
        }
    if (!crossings) {
        // A coarser edge runs 2, 4 or 8 tiles long, past the tile's cached cells. With the cells
        // within one of it cached, each seed is hashed and each field's farmland rule (five
        // heights) decided once, and those the tile has decided already are taken from its
        // cache; uncached, every change of field along the edge asked for both fields' rules
        // again (15% of a lattice-line tile's border stage, measured).
        const int64_t step = int64_t{1} << level;
        s.crossings.clear();
        if (crisp_fields(map, step)) {
            const int64_t cs = map.cell_samples();
            const int64_t a0 = FieldMap::floor_div(start, cs) - 1, a1 = FieldMap::floor_div(start + (n - 1) * step, cs) + 1;
            const int64_t b0 = FieldMap::floor_div(line, cs) - 1, b1 = b0 + 2;
            if (along_x) s.edge_fields.reset(map, a0, b0, a1, b1, &fields);
            else s.edge_fields.reset(map, b0, a0, b1, a1, &fields);
            edge_crossings(map, s.edge_fields, start, line, along_x, n, step, s.crossings);
        }
        crossings = &s.crossings;
    }
    for (const FieldCrossing& x : *crossings) forced.push_back(x.k);
    std::sort(forced.begin(), forced.end());
    forced.erase(std::unique(forced.begin(), forced.end()), forced.end());

    // The heights along the edge: the caller's (a tile's own side, from its grid) or sampled
    // here (a coarser edge). Both are the batch path's bits at the same global samples.
    if (profile.size() == static_cast<size_t>(n)) {
        s.profile.assign(profile.begin(), profile.end());
    } else {
        s.profile.resize(static_cast<size_t>(n));
        terrain.height_grid(level, along_x ? start : line, along_x ? line : start, along_x ? n : 1, along_x ? 1 : n,
                            s.profile.data(), s.terrain);
    }

    std::vector<int>& result = out.positions;
    if (params.sampling.mode != SamplingMode::Adaptive) {
        select_edge_samples(params, s.profile, start, line, along_x, level, s.sampling, result);
        result.insert(result.end(), forced.begin(), forced.end());
        std::sort(result.begin(), result.end());
        result.erase(std::unique(result.begin(), result.end()), result.end());
    } else {
        // The 1-D greedy rule between consecutive forced points.
        const double max_error_m = terrain.mesh_max_error_m(level);
        result.assign(1, 0);
        int from = 0;
        const auto run_to = [&](int to) {
            if (to <= from) return;
            greedy_edge_samples(std::span<const float>(s.profile).subspan(from, to - from + 1), max_error_m, s.edge_samples, s.piece);
            for (size_t a = 1; a < s.piece.size(); ++a) result.push_back(from + s.piece[a]);
            from = to;
        };
        for (int k : forced) run_to(k);
        run_to(n - 1);
    }
    out.heights.resize(result.size());
    for (size_t a = 0; a < result.size(); ++a) out.heights[a] = s.profile[static_cast<size_t>(result[a])];
}

void select_border(BuildContext& ctx, const Terrain& terrain, const FieldMap& map, const HeightGrid& g,
                   TileFields& fields, BorderScratch& s, BorderPoints& out) {
    ScopedStageTimer timer(ctx, Stage::Border);
    const WorldParams& params = terrain.params();
    const int n = g.samples, level = g.key.level;
    const int64_t last = (n - 1) * g.step;
    out.chain.clear();
    out.coarse_heights.clear();

    // The four sides in chain order: start, line, direction.
    struct Side {
        int64_t start, line;
        bool along_x;
    };
    const Side sides[4] = {{g.ix0, g.iz0, true}, {g.iz0, g.ix0 + last, false}, {g.ix0, g.iz0 + last, true}, {g.iz0, g.ix0, false}};
    // Each side, and the coarser polyline along the sides that lie on the coarser lattice.
    EdgeVertices* edge = s.sides;
    EdgeVertices* coarse = s.coarser_sides;
    double offset[4] = {0, 0, 0, 0};
    bool has_coarse[4] = {false, false, false, false};
    std::vector<float>& side_profile = s.side_profile;
    side_profile.resize(static_cast<size_t>(n));
    for (int k = 0; k < 4; ++k) {
        for (int a = 0; a < n; ++a)
            side_profile[static_cast<size_t>(a)] = k == kBottom ? g.height(a, 0) : k == kRight ? g.height(n - 1, a)
                                                 : k == kTop    ? g.height(a, n - 1)
                                                                : g.height(0, a);
        edge_vertices(terrain, map, fields, level, sides[k].start, sides[k].line, sides[k].along_x, &fields.crossings[k],
                      s, edge[k], &coarse[k], side_profile);
        if (!on_coarser_line(params, level, sides[k].line)) continue;
        const CoarserEdge c = coarser_edge(params, level, sides[k].start);
        for (int& p : coarse[k].positions) p *= 2;  // in this tile's samples from the coarse start
        offset[k] = static_cast<double>(c.offset);
        has_coarse[k] = true;
    }
    // A chain point's coarse height: from the first side through it that has a coarser polyline.
    const auto coarse_height = [&](glm::ivec2 p) {
        const int on[4] = {p.y == 0, p.x == n - 1, p.y == n - 1, p.x == 0};
        for (int k = 0; k < 4; ++k) {
            if (!on[k] || !has_coarse[k]) continue;
            const int along = sides[k].along_x ? p.x : p.y;
            return polyline_height(coarse[k], offset[k] + along);
        }
        return g.height(p.x, p.y);
    };
    const auto add = [&](int i, int j) {
        out.chain.emplace_back(i, j);
        out.coarse_heights.push_back(coarse_height(out.chain.back()));
    };
    walk_border_chain(n - 1, n - 1, edge[kBottom].positions, edge[kRight].positions, edge[kTop].positions,
                      edge[kLeft].positions, add);
}

} // namespace patchwork
