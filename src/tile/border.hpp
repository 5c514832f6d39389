// Stage 2, border: the vertices on the four tile edges, each edge chosen from that edge alone.
//
// An edge is named by its level, the global sample index where it starts, its line (the
// global sample index on the other axis) and its direction, so the two tiles that share it
// name it the same. Its points are chosen from the height profile along it (global samples,
// the same bits in both tiles) and the field crossings on it alone:
//  * adaptive mode: the 1-D greedy insertion (greedy_edge_samples) to the level's error bound,
//    piece by piece between forced points;
//  * paper mode: the interior's sampler (paper_sample) on the 1-D change of slope, with random
//    keys from the edge's global sample indices, plus the forced points.
// Both neighbours therefore produce bit-identical border vertices (DESIGN.md §2, seams).
//
// Nested borders (DESIGN.md §8). Forced points are the field crossings and, where the edge's
// line is also a line of the next coarser level's lattice, every vertex the coarser edge
// containing this one has on this stretch (chosen the same way, recursively, up to
// kMaxLevel). So the border vertices of a level-(L+1) edge are a subset of the level-L
// vertices on the same stretch, and a fine edge can fall back onto its coarse neighbour's
// polyline exactly: each border vertex also carries its height on that coarser polyline
// (`coarse_heights`), which the stitcher (lod_stitch.hpp) uses where a coarser tile is drawn
// next to this one.
//
//      (0,N-1) ◄──── top: line z+1, along x ──── (N-1,N-1)
//         │                                          ▲
//   left: line x, along z               right: line x+1, along z
//         ▼                                          │
//      (0,0) ──── bottom: line z, along x ────► (N-1,0)
//
// The chain starts at local sample (0, 0) and runs along +x first (the arrows), so consecutive
// chain points are the constrained border segments.
#pragma once

#include "patchwork/build_context.hpp"
#include "world/terrain_scratch.hpp"
#include "world/field_map.hpp"
#include "tile/fields.hpp"
#include "tile/greedy_mesher.hpp"
#include "tile/height_grid.hpp"
#include "tile/point_selection.hpp"
#include "patchwork/terrain.hpp"
#include "patchwork/world_params.hpp"

#include <glm/vec2.hpp>

#include <deque>
#include <span>
#include <vector>

namespace patchwork {

/// The border chain as local sample indices (i, j); each corner appears once.
struct BorderPoints {
    std::vector<glm::ivec2> chain;
    /// Per chain point, metres: where the point lies on a line of the next coarser level's
    /// lattice, its height on the polyline of that coarser level's edge (linear between the
    /// coarser edge's vertices, which are also points of this chain); elsewhere its own height.
    std::vector<float> coarse_heights;
};

/// One edge's vertices and heights.
struct EdgeVertices {
    std::vector<int> positions;   ///< ascending, in the edge's own samples, in [0, N-1]; 0 and N-1 included
    std::vector<float> heights;   ///< h_level at each position, metres
};

/// The coarser edges one scratch computed last (DESIGN.md §8). A coarser edge is a function of
/// the world and its name (level, start, line, direction) alone, and the 2^(L+1) level-0 tiles
/// along both sides of its stretch each need the level-L edge, so neighbours built on the same
/// thread (a region's rows, a streamer's ring) compute it once: without it a tile on the
/// origin's lines, which every level shares, computed twelve coarser edges a side (a quarter of
/// its instructions). Entries are keyed by Terrain::instance_id as well, so nothing of another
/// world matches. At most kCapacity entries; the one used longest ago is replaced.
class CoarserEdgeCache {
public:
    static constexpr size_t kCapacity = 128;

    /// The edge if it is held (and marks it used), else nullptr.
    const EdgeVertices* find(uint64_t terrain, int level, int64_t start, int64_t line, bool along_x);
    /// Holds a copy of `edge` under its name (replacing the least recently used entry when full).
    void store(uint64_t terrain, int level, int64_t start, int64_t line, bool along_x, const EdgeVertices& edge);
    /// Holds nothing afterwards (the entries keep their memory for the next stores).
    void clear();

private:
    struct Entry {
        uint64_t terrain = 0;
        int64_t start = 0, line = 0;
        int level = 0;
        bool along_x = false;
        uint64_t used = 0;  // the clock at its last find or store
        EdgeVertices edge;
    };
    std::vector<Entry> entries_;
    uint64_t clock_ = 0;
};

/// Reusable buffers for the border stage.
struct BorderScratch {
    SamplingScratch sampling;
    TerrainScratch terrain;
    std::vector<float> profile;
    std::vector<int> piece;
    EdgeSampleScratch edge_samples;        ///< the 1-D greedy rule's stack
    std::vector<int> forced;
    std::vector<FieldCrossing> crossings;
    TileFields edge_fields;                ///< edge_vertices: the seeds and farmland flags along a coarser edge
    std::vector<float> side_profile;       ///< select_border: one side's heights from the grid
    EdgeVertices sides[4], coarser_sides[4];  ///< select_border: each side, and the coarser polyline along it
    std::deque<EdgeVertices> coarser_edges;   ///< edge_vertices' recursion: the coarser edge at each level
    CoarserEdgeCache coarser_cache;           ///< edge_vertices: coarser edges computed for earlier tiles
};

/// Chooses the samples along one edge (paper mode's 1-D sampler): from its height profile (N
/// heights, in order of increasing global index), its global start index along the edge, the
/// global index `line` of the edge's line on the other axis, its direction and its level (the
/// profile's samples are 2^level global samples apart). Returns ascending positions in
/// [0, N-1], always including 0 and N-1.
void select_edge_samples(const WorldParams& params, std::span<const float> profile,
                         int64_t start, int64_t line, bool along_x, int level, SamplingScratch& scratch,
                         std::vector<int>& out);

/// The vertices of the level-`level` edge of N samples starting at global index `start` on
/// global line `line` (nested: includes the coarser edge's vertices on this stretch).
/// `crossings` are the edge's field crossings if the caller has them (else they are found, with
/// the cells along the edge cached in `scratch`: a coarser edge runs far past its tile's cells,
/// whose cache `fields` is, and those it holds are copied from it).
/// Where the line is also a line of level + 1, the coarser edge containing this one goes to
/// `coarser` (when given). `profile`: the N heights along the edge if the caller has them (a
/// tile's own side, from its grid); otherwise they are sampled.
void edge_vertices(const Terrain& terrain, const FieldMap& map, const TileFields& fields, int level, int64_t start,
                   int64_t line, bool along_x, const std::vector<FieldCrossing>* crossings, BorderScratch& scratch,
                   EdgeVertices& out, EdgeVertices* coarser = nullptr, std::span<const float> profile = {});

/// Builds the border chain of a tile and its coarse heights. Every field crossing in `fields`
/// becomes a border vertex, and so does every vertex of a coarser edge on the tile's sides.
void select_border(BuildContext& ctx, const Terrain& terrain, const FieldMap& map, const HeightGrid& grid,
                   TileFields& fields, BorderScratch& scratch, BorderPoints& out);

} // namespace patchwork
