// Greedy insertion (Garland & Heckbert 1995) into CGAL's constrained Delaunay triangulation.
// See greedy_mesher.hpp for the method. One of the two files that include CGAL.
//
//   greedy_mesh
//     ├─ insert the border chain, constrain it, scan every face          (initial queue)
//     └─ loop: pop the worst candidate
//          ├─ stale (its face has changed since)? skip
//          ├─ insert the sample (in a face or on an edge)
//          ├─ settle co-circular diagonals around the new vertex by error
//          └─ rescan the faces around the new vertex, queue those above max_error
#include "tile/greedy_mesher.hpp"

#include "tile/cgal_cdt.hpp"
#include "core/scratch_vector.hpp"
#include "tile/triangle_scan.hpp"

#include <algorithm>
#include <array>
#include <cassert>
#include <cmath>
#include <bit>

namespace patchwork {

using cgal::Cdt;
using cgal::Point;
using Face = Cdt::Face_handle;
using Vertex = Cdt::Vertex_handle;

namespace {

// Candidates ordered by error, in buckets of 1/128 of an octave (the float's exponent and top
// 7 mantissa bits), last in first out inside a bucket. Push and pop are O(1) and touch one
// bucket's end, where a binary heap of a million entries spent most of its time on cache
// misses (measured: 34% of meshing ref-world1025 at 0.001). The order is greedy to within 0.55%
// of the error, and deterministic.
class CandidateQueue {
public:
    struct Entry {
        float error;
        uint32_t sample;
        Face face;
    };
    using Buckets = ScratchVector<ScratchVector<Entry>>;

    /// Every entry's error is above `floor` (>= 0). The buckets are the caller's, emptied here
    /// and kept with their capacity.
    CandidateQueue(float floor, Buckets& buckets) : base_(key(floor + 0.0f)), buckets_(buckets) {  // (−0's bits are not 0's)
        for (auto& b : buckets_) b.clear();
    }

    void push(const Entry& e) {
        const size_t b = key(e.error) - base_;
        if (b >= buckets_.size()) buckets_.resize(b + 1);
        buckets_[b].push_back(e);
        top_ = std::max(top_, b);
        ++size_;
    }
    bool pop(Entry& e) {
        if (size_ == 0) return false;
        while (buckets_[top_].empty()) --top_;
        e = buckets_[top_].back();
        buckets_[top_].pop_back();
        --size_;
        return true;
    }

private:
    static uint32_t key(float e) { return std::bit_cast<uint32_t>(e) >> 16; }  // monotonic for e >= 0

    uint32_t base_;
    Buckets& buckets_;
    size_t top_ = 0;
    size_t size_ = 0;
};

} // namespace

// The mesher's buffers, kept by the caller from one call to the next (DESIGN.md §4): grown from
// nothing for every tile they cost fresh memory and a few hundred allocations (the queue's
// buckets alone).
struct GreedyMeshScratch::Buffers {
    CandidateQueue::Buckets buckets;
    ScratchVector<glm::ivec2> vertices;
    ScratchVector<Vertex> handles;
    ScratchVector<std::array<uint32_t, 3>> triangles;
    ScratchVector<std::array<uint32_t, 3>> sorted;  // sort_by_first_index's output
    ScratchVector<uint32_t> starts;                 // where each first index's triangles begin in it
};

GreedyMeshScratch::GreedyMeshScratch() : buffers_(std::make_unique<Buffers>()) {}
GreedyMeshScratch::~GreedyMeshScratch() = default;
GreedyMeshScratch::GreedyMeshScratch(GreedyMeshScratch&&) noexcept = default;
GreedyMeshScratch& GreedyMeshScratch::operator=(GreedyMeshScratch&&) noexcept = default;

namespace {

using MesherBuffers = GreedyMeshScratch::Buffers;

class GreedyMesher {
public:
    GreedyMesher(const GridView& grid, const GreedyMeshOptions& options, MesherBuffers& buffers)
        : g_(grid), opt_(options), vertices_(buffers.vertices), handles_(buffers.handles), triangles_(buffers.triangles),
          sorted_(buffers.sorted), starts_(buffers.starts),
          queue_(static_cast<float>(options.max_error), buffers.buckets) {
        vertices_.clear();
        handles_.clear();
        triangles_.clear();
    }

    void run(std::span<const glm::ivec2> border, std::span<const GridSegment> constraints, GreedyMeshResult& out);

private:
    // A vertex's sample, from CGAL's own copy of it (small integers, so exact in doubles): one
    // dependent load fewer than our vertex array, on the path of every scan and in-circle test.
    static glm::ivec2 pos(Vertex v) {
        const Point& p = v->point();
        return {static_cast<int>(p.x()), static_cast<int>(p.y())};
    }
    TriangleWorst scan(glm::ivec2 p0, glm::ivec2 p1, glm::ivec2 p2) const { return worst_(g_, p0, p1, p2); }
    TriangleWorst scan(Face f) const { return scan(pos(f->vertex(0)), pos(f->vertex(1)), pos(f->vertex(2))); }
    void queue_face(Face f);
    bool settle_edge(Face f, int i);
    void settle_cocircular(Vertex v);
    void settle_all();
    Vertex add_vertex(glm::ivec2 p, Cdt::Locate_type lt, Face f, int li);
    void sort_by_first_index();

    const GridView& g_;
    const WorstInTriangleFn worst_ = worst_in_triangle_for(g_);
    const bool small_grid_ = g_.width <= 8192 && g_.height <= 8192;  // coordinates below 2^13: in_circle in 64 bits
    GreedyMeshOptions opt_;
    uint32_t cocircular_ = 0;  // in-circle tests that found four points on one circle (cgal::Kernel)
    Cdt cdt_{cgal::Kernel(&cocircular_, small_grid_)};
    ScratchVector<glm::ivec2>& vertices_;
    ScratchVector<Vertex>& handles_;
    ScratchVector<std::array<uint32_t, 3>>& triangles_;
    ScratchVector<std::array<uint32_t, 3>>& sorted_;
    ScratchVector<uint32_t>& starts_;
    CandidateQueue queue_;
};

// Records the face's worst sample on the face and queues it when above the bound. A face that
// changes later (split, flipped) is rescanned and records a new candidate, which is how a
// queue entry is recognised as stale: it no longer matches what its face records. Inserting
// points and flipping edges reuse CGAL's faces and never free one, so the handle stays valid.
void GreedyMesher::queue_face(Face f) {
    if (cdt_.is_infinite(f)) return;
    const TriangleWorst s = scan(f);
    cgal::FaceCandidate& c = f->info();
    c.error = static_cast<float>(s.error);
    c.sample = s.error < 0.0 ? UINT32_MAX : static_cast<uint32_t>(s.y) * static_cast<uint32_t>(g_.width) + static_cast<uint32_t>(s.x);
    if (s.error > opt_.max_error) queue_.push({c.error, c.sample, f});
}

// Where the four points around edge (f, i) lie on one circle, both diagonals are Delaunay:
// keep the one whose two triangles have the smaller worst error. Returns whether it flipped.
bool GreedyMesher::settle_edge(Face f, int i) {
    if (cdt_.is_infinite(f) || f->is_constrained(i)) return false;
    if (cdt_.is_infinite(f->neighbor(i))) return false;
    const glm::ivec2 pv = pos(f->vertex(i)), pa = pos(f->vertex(Cdt::ccw(i))), pb = pos(f->vertex(Cdt::cw(i)));
    const glm::ivec2 pw = pos(cdt_.mirror_vertex(f, i));
    // Tiles (257 samples) and most images take the 64-bit test (the mesh stage 1-2% faster).
    const bool cocircular = small_grid_ ? cgal::in_circle<int64_t>(pv, pa, pb, pw) == 0 : cgal::in_circle<__int128>(pv, pa, pb, pw) == 0;
    if (!cocircular) return false;
    // The neighbour is not around the new vertex, so the candidate it records is current.
    const double now = std::max(scan(pv, pa, pb).error, static_cast<double>(f->neighbor(i)->info().error));
    // The flip's worst is the larger of its two triangles': where the first alone is no better,
    // the second need not be scanned.
    const double flip_first = scan(pv, pa, pw).error;
    if (!(flip_first < now)) return false;
    const double flip = std::max(flip_first, scan(pv, pw, pb).error);
    if (!(flip < now)) return false;
    cdt_.flip(f, i);
    return true;
}

// The edges opposite a new vertex v: the only ones its insertion made (or kept) by the
// triangulator's own tie-break.
void GreedyMesher::settle_cocircular(Vertex v) {
    for (int round = 0; round < 64; ++round) {
        bool flipped = false;
        Cdt::Face_circulator fc = cdt_.incident_faces(v), done = fc;
        do {
            Face f = fc;
            if (!cdt_.is_infinite(f) && settle_edge(f, f->index(v))) {
                flipped = true;
                break;  // the circulator is invalid now; start again
            }
        } while (++fc != done);
        if (!flipped) return;
    }
}

// Every edge of the initial (border-only) triangulation.
void GreedyMesher::settle_all() {
    for (int round = 0; round < 16; ++round) {
        bool flipped = false;
        for (auto f = cdt_.finite_faces_begin(); f != cdt_.finite_faces_end(); ++f)
            for (int i = 0; i < 3; ++i) flipped |= settle_edge(f, i);
        if (!flipped) return;
    }
}

Vertex GreedyMesher::add_vertex(glm::ivec2 p, Cdt::Locate_type lt, Face f, int li) {
    const Vertex v = cdt_.insert(Point(p.x, p.y), lt, f, li);
    v->info() = static_cast<uint32_t>(vertices_.size());
    vertices_.push_back(p);
    handles_.push_back(v);
    return v;
}

// The canonical order (the triples sorted) without a comparison sort: std::sort of the triples
// was 4% of a level-6 tile's 5,000 triangles, mostly mispredicted branches. The first index
// leads, so a counting sort by it, then an insertion sort of each vertex's few triangles (two
// on average) by the other two.
void GreedyMesher::sort_by_first_index() {
    const size_t nv = vertices_.size();
    starts_.assign(nv + 1, 0);
    for (const auto& t : triangles_) ++starts_[t[0] + 1];
    for (size_t v = 0; v < nv; ++v) starts_[v + 1] += starts_[v];
    sorted_.resize(triangles_.size());
    for (const auto& t : triangles_) sorted_[starts_[t[0]]++] = t;  // starts_[v] ends at v + 1's start
    for (size_t v = 0, begin = 0; v < nv; begin = starts_[v++])
        for (size_t a = begin + 1; a < starts_[v]; ++a)
            for (size_t b = a; b > begin && sorted_[b] < sorted_[b - 1]; --b) std::swap(sorted_[b], sorted_[b - 1]);
    triangles_.swap(sorted_);
}

void GreedyMesher::run(std::span<const glm::ivec2> border, std::span<const GridSegment> constraints,
                       GreedyMeshResult& out) {
    assert(border.size() >= 3 && "greedy_mesh(): the border chain needs at least three points");
    assert(g_.width < 32768 && g_.height < 32768 && "greedy_mesh(): edge functions are 32-bit");
    for (const glm::ivec2& p : border) {
        const Vertex v = cdt_.insert(Point(p.x, p.y), handles_.empty() ? Face() : handles_.back()->face());
        v->info() = static_cast<uint32_t>(vertices_.size());
        vertices_.push_back(p);
        handles_.push_back(v);
    }
    assert(cdt_.number_of_vertices() == border.size() && "greedy_mesh(): duplicate border points");
    // Each side of the chain joins neighbours on the hull, so it is an edge already.
    for (size_t k = 0; k < border.size(); ++k) cdt_.constrain(handles_[k], handles_[(k + 1) % border.size()]);
    // Constraint ends: border points already are vertices; an interior end is added once.
    const auto vertex_at = [&](glm::ivec2 p) {
        const size_t before = cdt_.number_of_vertices();
        const Vertex v = cdt_.insert(Point(p.x, p.y), handles_.back()->face());
        if (cdt_.number_of_vertices() != before) {
            v->info() = static_cast<uint32_t>(vertices_.size());
            vertices_.push_back(p);
            handles_.push_back(v);
        }
        return v;
    };
    for (const GridSegment& s : constraints) {
        const Vertex a = vertex_at(s.a), b = vertex_at(s.b);
        cdt_.insert_constraint(a, b);
    }
    settle_all();
    for (auto f = cdt_.finite_faces_begin(); f != cdt_.finite_faces_end(); ++f) queue_face(f);

    // Every border point is on the hull and interior insertions never add hull points, so the
    // face count is 2n - h - 2 (Euler) without asking CGAL.
    const int64_t hull = static_cast<int64_t>(border.size());
    out.budget_reached = false;
    CandidateQueue::Entry c;
    while (queue_.pop(c)) {
        const Face f = c.face;
        if (f->info().sample != c.sample || f->info().error != c.error) continue;  // stale

        const int64_t faces = 2 * static_cast<int64_t>(vertices_.size()) - hull - 2;
        if (opt_.max_triangles && static_cast<uint64_t>(faces + 2) > opt_.max_triangles) {
            out.budget_reached = true;
            break;
        }
        const glm::ivec2 p{static_cast<int>(c.sample % static_cast<uint32_t>(g_.width)),
                           static_cast<int>(c.sample / static_cast<uint32_t>(g_.width))};
        const glm::ivec2 q0 = pos(f->vertex(0)), q1 = pos(f->vertex(1)), q2 = pos(f->vertex(2));
        const int64_t o0 = orient(q1, q2, p), o1 = orient(q2, q0, p), o2 = orient(q0, q1, p);
        if ((o0 == 0) + (o1 == 0) + (o2 == 0) > 1) continue;  // a corner (error ~1e-17): nothing to gain
        Cdt::Locate_type lt = Cdt::FACE;
        int li = 0;
        if (o0 == 0) lt = Cdt::EDGE, li = 0;
        else if (o1 == 0) lt = Cdt::EDGE, li = 1;
        else if (o2 == 0) lt = Cdt::EDGE, li = 2;
        cocircular_ = 0;
        const Vertex v = add_vertex(p, lt, f, li);
        if (cocircular_ != 0) settle_cocircular(v);  // else no diagonal around v has a choice
        Cdt::Face_circulator nc = cdt_.incident_faces(v), ndone = nc;
        do queue_face(nc);
        while (++nc != ndone);
    }

    out.valid = opt_.check_validity && cdt_.is_valid();
    out.vertices.assign(vertices_.begin(), vertices_.end());
    // Each triangle from its smallest index.
    triangles_.reserve(static_cast<size_t>(2 * vertices_.size()));
    for (auto f = cdt_.finite_faces_begin(); f != cdt_.finite_faces_end(); ++f) {
        std::array<uint32_t, 3> t = {f->vertex(0)->info(), f->vertex(1)->info(), f->vertex(2)->info()};
        std::rotate(t.begin(), std::min_element(t.begin(), t.end()), t.end());
        triangles_.push_back(t);
    }
    if (opt_.canonical_order) sort_by_first_index();
    out.indices.clear();
    out.indices.reserve(triangles_.size() * 3);
    for (const auto& t : triangles_) out.indices.insert(out.indices.end(), t.begin(), t.end());
}

} // namespace

void greedy_mesh(const GridView& grid, std::span<const glm::ivec2> border, const GreedyMeshOptions& options,
                 GreedyMeshScratch& scratch, GreedyMeshResult& out, std::span<const GridSegment> constraints) {
    GreedyMesher mesher(grid, options, scratch.buffers());
    mesher.run(border, constraints, out);
}

void greedy_edge_samples(std::span<const float> profile, double max_error, EdgeSampleScratch& scratch, std::vector<int>& out) {
    const int n = static_cast<int>(profile.size());
    out.clear();
    out.push_back(0);
    if (n < 2) return;
    // Split recursively at the worst sample. Without a budget the order of splits does not
    // matter, so this is the 1-D greedy insertion; an explicit stack keeps it iterative.
    std::vector<std::pair<int, int>>& stack = scratch.stack;
    std::vector<int>& picks = scratch.picks;
    stack.assign(1, {0, n - 1});
    picks.clear();
    while (!stack.empty()) {
        const auto [a, b] = stack.back();
        stack.pop_back();
        const double za = profile[a], dz = static_cast<double>(profile[b]) - za;
        double worst = -1.0;
        int at = -1;
        for (int k = a + 1; k < b; ++k) {
            const double e = std::abs(static_cast<double>(profile[k]) - (za + dz * (k - a) / (b - a)));
            if (e > worst) worst = e, at = k;
        }
        if (at < 0 || !(worst > max_error)) continue;
        picks.push_back(at);
        stack.push_back({at, b});
        stack.push_back({a, at});
    }
    std::sort(picks.begin(), picks.end());
    out.insert(out.end(), picks.begin(), picks.end());
    out.push_back(n - 1);
}

} // namespace patchwork
