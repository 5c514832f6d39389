// Stage 2a, fields: the patchwork's boundaries inside a tile, as constraint segments for the
// mesh, and the points where they cross the tile's edges.
//
// Crossings are found from each edge alone, so both tiles that share an edge find the same
// ones: walk the edge's samples, and where field_at changes from field A to field B between
// two samples, the boundary crosses at the point of the edge line equidistant from A's and
// B's seeds (computed from those two seeds and the line only), rounded to the nearest sample
// of the two. The border stage makes every crossing a border vertex.
//
// Inside the tile, each field's Voronoi cell is the tile rectangle clipped by the bisector
// half-planes against every seed in the 5×5 cells around it (Sutherland & Hodgman,
// "Reentrant polygon clipping", 1974). Each cell edge between fields A and B, with at least
// one of them farmland, becomes a segment: its ends inside the tile rounded to the nearest
// sample (kept off the border), its ends on the border replaced by the edge's crossing for
// {A, B}. A segment that would cross another one or pass through a vertex after rounding is
// dropped (rare; its two fields then simply meet without a crisp line there).
//
// Levels of detail (DESIGN.md §8): the field map is global, on the level-0 lattice, so every
// level shows the same fields. A level-L grid finds crossings and segments the same way on
// its own samples (2^L global samples apart) while a field cell is at least
// kCrispFieldSamples of them wide; on coarser levels fields are too small to draw crisply and
// are only painted (each farmable triangle takes the mean colour of the fields under it).
#pragma once

#include "patchwork/build_context.hpp"
#include "world/field_map.hpp"
#include "tile/grid_view.hpp"
#include "tile/height_grid.hpp"
#include "patchwork/tile_mesh.hpp"

#include <glm/vec2.hpp>

#include <array>
#include <vector>

namespace patchwork {

/// A level draws crisp field boundaries while a field cell is at least this many of its
/// samples across (coarser, a field is a few pixels at most where such tiles are drawn).
inline constexpr int64_t kCrispFieldSamples = 8;

/// Whether a grid of `step` global samples between samples draws crisp field boundaries.
inline bool crisp_fields(const FieldMap& map, int64_t step) {
    return step == 1 || map.cell_samples() >= kCrispFieldSamples * step;
}

/// A field boundary crossing a tile edge: position k along the edge (samples from the edge's
/// start, in [0, N-1]) and the two fields.
struct FieldCrossing {
    int k = 0;
    FieldId a, b;  ///< the field before k and the one after (along the edge's direction)
};

/// A constraint segment in tile-local sample coordinates.
using FieldSegment = GridSegment;

/// Tile sides in border-chain order.
enum TileSide : int { kBottom = 0, kRight = 1, kTop = 2, kLeft = 3 };

/// The fields stage's buffers (and the Voronoi cells' that scatter asks for), reused from one
/// tile to the next by whoever owns the pipeline's scratch.
struct FieldsScratch {
    /// A vertex of a cell polygon being clipped; `label` names the edge from it to the next:
    /// >= 0 an index into `neighbours`, < 0 a tile side (-1 - side).
    struct PolyVertex {
        double x, z;
        int label;
    };
    std::vector<PolyVertex> poly, next;   ///< the polygon, and the clip's output
    std::vector<FieldId> neighbours;      ///< the fields across the polygon's bisector edges
    std::vector<glm::ivec2> points;       ///< build_tile_fields: the segments' ends and crossings
    std::vector<GridSegment> kept;        ///< build_tile_fields: the segments that survive rounding
    std::vector<FieldId> painted;         ///< paint_fields: every field painted, to count them
};

struct TileFields {
    /// Crossings per side, ascending along the side's own direction (+x for bottom and top,
    /// +z for left and right), i.e. in order of increasing global sample index.
    std::array<std::vector<FieldCrossing>, 4> crossings;
    std::vector<FieldSegment> segments;
    /// A cache of the seeds and farmland flags of the cells around the tile (a seed costs two
    /// hashes, a farmland flag five height samples). Outside the window it falls back to map.
    /// Where `known` (another cache of the same map) covers a cell, its seed and farmland flag
    /// are copied instead of computed again.
    void reset(const FieldMap& map, int64_t cx0, int64_t cz0, int64_t cx1, int64_t cz1, const TileFields* known = nullptr);
    SamplePos seed(const FieldMap& map, FieldId f);
    FieldId field_at(const FieldMap& map, const SamplePos& p);
    bool is_farmland(const FieldMap& map, FieldId f);

private:
    int64_t cx0_ = 0, cz0_ = 0;
    int64_t w_ = 0, h_ = 0;
    std::vector<SamplePos> seeds_;
    std::vector<int8_t> farmland_;  // -1: not known yet
    const FieldMap* map_ = nullptr;
    int64_t index(FieldId f) const;
};

/// One edge of a field's whole Voronoi cell, in the frame of the field's grid cell: samples
/// from the cell's corner (cx * cell_samples, cz * cell_samples). Every tile that asks computes
/// it in this same frame with the same arithmetic, so the bits agree wherever it is asked.
struct VoronoiEdge {
    double x0, z0, x1, z1;  ///< counter-clockwise around the cell
    FieldId other;          ///< the field across this edge
};

/// The Voronoi cell of field `c`: its edges, counter-clockwise.
void voronoi_cell(const FieldMap& map, TileFields& cache, FieldId c, FieldsScratch& scratch, std::vector<VoronoiEdge>& out);

/// Finds the crossings along one edge: n samples `step` global samples apart from global index
/// `start` along x (along_x) or z, on the line at global index `line` of the other axis.
/// Positions k are in the edge's own samples. None where crisp_fields(map, step) is false.
void edge_crossings(const FieldMap& map, TileFields& cache, int64_t start, int64_t line, bool along_x, int n,
                    int64_t step, std::vector<FieldCrossing>& out);

/// Computes the tile's crossings and constraint segments.
void build_tile_fields(BuildContext& ctx, const FieldMap& map, const HeightGrid& grid, FieldsScratch& scratch, TileFields& out);

/// Part of the shade stage: recolours each terrain triangle whose centroid lies in a farmland
/// field (FieldMap::is_farmland: the rule is the field's, decided at its seed) and above the
/// water, with its field's crop colour, so a field is one colour out to its constrained
/// boundary. On levels without crisp fields a farmable triangle takes the mean crop colour
/// of the fields at four points of it (its centroid and the midpoints towards its corners;
/// the triangle's own farmland test stands for theirs). Returns the number of distinct fields
/// painted.
uint32_t paint_fields(BuildContext& ctx, const FieldMap& map, const HeightGrid& grid, TileFields& fields, FieldsScratch& scratch,
                      TileMesh& mesh);

} // namespace patchwork
