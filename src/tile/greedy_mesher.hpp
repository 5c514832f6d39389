// Error-bounded adaptive meshing of a height grid by greedy insertion (Garland & Heckbert,
// "Fast Polygonal Approximation of Terrains and Height Fields", CMU-CS-95-181, 1995).
//
// Start from a closed, constrained border chain (the tile's stitched border), then repeatedly
// insert the interior sample with the largest vertical error into the constrained Delaunay
// triangulation (CGAL), until no sample is off by more than max_error or the next insertion
// would exceed max_triangles. Each triangle keeps its own worst sample; a bucketed priority
// queue orders them (greedy to within 0.55% of the error), and an entry whose triangle has
// since changed is recognised and skipped. Only the triangles around a new vertex are
// rescanned, so the total work is about (samples × log).
//
// Ties the triangulator would break arbitrarily are broken by error instead: where a new
// vertex's opposite edge has its four points on one circle (common on a grid: both diagonals
// are Delaunay), the diagonal whose two triangles have the smaller maximum error is kept.
//
// Border samples are never inserted: the border chain is fixed (its points come from
// greedy_edge_samples along each edge, so it meets max_error too and neighbours agree).
#pragma once

#include "tile/grid_view.hpp"

#include <glm/vec2.hpp>

#include <cstdint>
#include <memory>
#include <span>
#include <utility>
#include <vector>

namespace patchwork {

struct GreedyMeshOptions {
    double max_error = 0.0;         ///< stop when every sample is within this (grid height units); >= 0
    uint64_t max_triangles = 0;     ///< triangle budget; 0 = unlimited
    bool check_validity = false;    ///< run CGAL's is_valid() at the end (tests; slow)
    /// Sort the triangles into the canonical order described in GreedyMeshResult (tiles need it
    /// for their content hash). Without it the order is still deterministic: the
    /// triangulation's own, which depends only on the input.
    bool canonical_order = true;
};

struct GreedyMeshResult {
    /// Vertices as sample coordinates: the border chain first (in the given order), then the
    /// constraints' interior ends, then the inserted samples in insertion order.
    std::vector<glm::ivec2> vertices;
    /// Three vertex indices per triangle, counter-clockwise in (i, j) — i to the right, j up —
    /// each rotated to start at its smallest index, triangles sorted (with canonical_order).
    std::vector<uint32_t> indices;
    bool budget_reached = false;  ///< stopped by max_triangles before max_error was met
    bool valid = false;           ///< CGAL's is_valid() passed (only when check_validity)
};

/// The buffers greedy_mesh reuses from one call to the next — the vertex and triangle arrays, the
/// candidate queue's buckets — so that a warm call allocates nearly nothing (fresh memory is slow
/// on the development VM). One per thread, owned by the caller (TerrainStages holds the tile
/// pipeline's). Opaque: its contents hold CGAL's handles, and only greedy_mesher.cpp includes
/// CGAL.
class GreedyMeshScratch {
public:
    GreedyMeshScratch();
    ~GreedyMeshScratch();
    GreedyMeshScratch(GreedyMeshScratch&&) noexcept;
    GreedyMeshScratch& operator=(GreedyMeshScratch&&) noexcept;

    struct Buffers;  ///< greedy_mesher.cpp
    Buffers& buffers() { return *buffers_; }

private:
    std::unique_ptr<Buffers> buffers_;
};

/// The buffers of greedy_edge_samples, reused from one edge to the next.
struct EdgeSampleScratch {
    std::vector<std::pair<int, int>> stack;  ///< segments still to split
    std::vector<int> picks;                  ///< the split points, in the order found
};

/// Meshes `grid`. `border` is the closed chain of boundary samples, counter-clockwise in (i, j),
/// starting anywhere, including the four corners; every sample on the grid's outer rows and
/// columns not in the chain must be within max_error of the chain's linear interpolation.
/// `constraints` are segments no triangle may cross (field boundaries): their ends are border
/// chain points or interior samples, and they may meet only at their ends. Their interior ends
/// become vertices right after the border.
void greedy_mesh(const GridView& grid, std::span<const glm::ivec2> border, const GreedyMeshOptions& options,
                 GreedyMeshScratch& scratch, GreedyMeshResult& out, std::span<const GridSegment> constraints = {});

/// The 1-D version along one edge: given `profile` (heights in order along the edge), returns
/// ascending positions in [0, n-1], always 0 and n-1, such that linear interpolation between
/// consecutive positions is within max_error of every sample. A segment whose worst sample is
/// off by more is split there (the first such sample on ties); the result depends only on the
/// profile and max_error, so both tiles that share an edge choose the same points.
void greedy_edge_samples(std::span<const float> profile, double max_error, EdgeSampleScratch& scratch, std::vector<int>& out);

} // namespace patchwork
