// Level-of-detail selection (DESIGN.md §8): which quadtree tiles to want for a camera, and which
// of those to draw while some are still being built. Plain C++, no GL: shared by the viewer and
// by `export --view`, tested without a window.
//
//   select_lod(view, world, previous)      the wanted cut: a disjoint, balanced cover of the
//        |                                 view disk, each visible tile within the pixel bound
//        v
//   TileStreamer::update(cut.keys(), keep) builds what is wanted, keeps what is drawn
//        |
//        v
//   drawn_tiles(cut, resident)             what to draw this frame: resident tiles, a parent
//                                          until all its children are resident; keep = result
//
// Screen-space error. A tile of level L whose mesh is within geometric_error_m[L] metres of
// the true surface, seen from distance d, deviates on screen by at most
//     e = geometric_error_m[L] · viewport_height_px / (2 · tan(fov_y / 2) · d)   pixels,
// where d is the distance from the camera to the tile's 3-D box (its x, z square times the
// world's height range). The box is conservative: no point of the tile is nearer than d, so e
// is an upper bound whatever the tile's shape.
//
// Coordinates: world metres, y up; level-0 tile (x, z) covers [x·S, (x+1)·S) × [z·S, (z+1)·S)
// and TileKey{L, x, z} covers 2^L × 2^L of them (tile_coord.hpp). Boxes are measured from the
// camera in integer tiles plus a fraction, so a camera 2^31 tiles from the origin selects the
// same cut as one near it (up to the 1e-4 m that a double holds at 5.5e11 m).
#pragma once

#include "patchwork/tile_coord.hpp"

#include <glm/vec3.hpp>

#include <array>
#include <cstddef>
#include <functional>
#include <vector>

namespace patchwork {

/// The camera, as the selection sees it. The frustum has no roll: its horizontal edges are level
/// (right = direction × up). Within about 2.6° of straight up or down, where roll is undefined, a
/// square frustum that contains the view at every roll is used instead.
struct LodView {
    glm::dvec3 camera{0.0, 0.0, 0.0};     ///< eye position [Units: world metres] [Limit: finite, |x|, |z| < 2^50 tiles]
    glm::dvec3 direction{0.0, 0.0, -1.0}; ///< view direction; need not be unit [Limit: finite, nonzero]
    double fov_y_deg = 60.0;              ///< vertical field of view [Units: degrees] [Limit: (0, 180)]
    int viewport_height_px = 720;         ///< [Units: pixels] [Limit: > 0]
    double pixel_error = 2.0;             ///< screen-space error bound [Units: pixels] [Limit: > 0]
    double view_distance_m = 30000.0;     ///< tiles whose nearest point in (x, z) is farther are left out [Units: metres] [Limit: > 0]
    double aspect = 16.0 / 9.0;           ///< viewport width / height, for the frustum [Limit: > 0]
    /// Visible tiles whose box is nearer than this are split down to level 0 whatever their
    /// error: trees, hedgerows and sheep live on level 0 only, so this is how far they are
    /// drawn (the viewer fades them out before it) [Units: metres] [Limit: finite, >= 0]
    double full_detail_m = 0.0;
    /// The most tiles the cut may hold; a view that needs more (a tiny pixel_error over a long
    /// view distance) throws instead of growing without bound [Limit: >= 1]
    size_t max_tiles = size_t{1} << 16;
};

/// What the selection needs to know about the world's tiles.
struct LodWorld {
    double tile_size_m = 256.0;  ///< level-0 tile edge [Units: metres] [Limit: > 0]
    /// Each level's mesh error bound [Units: metres] [Limit: finite, >= 0, non-decreasing with
    /// level]. The default (0.5 m · 2^L) is about the default world's; lod_world() (lod_world.hpp)
    /// gives any world's own bounds.
    std::array<double, kMaxLevel + 1> geometric_error_m = [] {
        std::array<double, kMaxLevel + 1> e{};
        for (int l = 0; l <= kMaxLevel; ++l) e[static_cast<size_t>(l)] = 0.5 * static_cast<double>(int64_t{1} << l);
        return e;
    }();
    double height_min_m = -30.0;  ///< lowest terrain height anywhere [Units: metres] [Limit: finite, <= height_max_m]
    double height_max_m = 600.0;  ///< highest terrain height anywhere [Units: metres] [Limit: finite]
    int max_level = kMaxLevel;    ///< the coarsest level, whose tiles are the roots [Limit: [0, kMaxLevel]]
};

/// One selected tile.
struct LodTile {
    TileKey key;
    bool visible = false;          ///< its box meets the view frustum (conservative: may be true for a box just outside a corner)
    double distance_m = 0.0;       ///< camera to the tile's 3-D box [Units: metres]; 0 when the camera is inside it
    double screen_error_px = 0.0;  ///< the bound above [Units: pixels]; +inf when distance_m is 0
};

/// A quadtree cut: a disjoint cover of the level-0 tiles within the view distance.
struct LodCut {
    /// Priority order: visible tiles first, then by distance_m, then by key (so the order is a
    /// pure function of the inputs).
    std::vector<LodTile> tiles;
    /// Tiles split only to keep neighbours within one level, beyond those the error asked for.
    size_t balance_splits = 0;

    /// The keys in priority order, for TileStreamer::update.
    std::vector<TileKey> keys() const {
        std::vector<TileKey> k;
        k.reserve(tiles.size());
        for (const LodTile& t : tiles) k.push_back(t.key);
        return k;
    }
};

/// Picks the quadtree cut for a camera.
///
///  * Roots: the level-`max_level` tiles that meet the view disk (radius view_distance_m around
///    the camera, in x, z). A tile is split while it is visible, its level is above 0 and its
///    screen-space error exceeds pixel_error; a camera inside a tile's box splits it down to
///    level 0. Children wholly beyond the view distance are left out.
///  * Tiles outside the frustum are not refined for error: they stay as coarse as balance allows.
///    They are in the cut (visible = false) so the area is covered, neighbours are known, and
///    the streamer can load them cheaply for when the camera turns.
///  * Balance: any two selected tiles that touch — along an edge or only at a corner — differ
///    by at most one level. The coarser one is split until that holds. Corners are balanced too:
///    it costs 0-12 % more tiles in the scenes measured and makes "one level" true of every
///    contact, so a renderer never meets a corner vertex two levels away.
///  * Hysteresis: with `previous` (the last cut, any camera), a tile that was split there (the
///    previous cut holds descendants of it) stays split unless its error falls below
///    pixel_error / hysteresis; any other tile splits only when its error exceeds pixel_error.
///    A camera wobbling across a threshold therefore does not flicker between two cuts.
///    `hysteresis` >= 1; 1 turns it off.
///
/// Throws patchwork::Error naming the field when an input is out of its limit.
/// Cost: O(tiles selected + roots), a few hash look-ups per tile. The 300 m horizon view with
/// the defaults (82 tiles, levels 0-6) takes a median 21 µs, p99 48 µs, on one core of an AMD
/// EPYC (standalone timing loop, -O2). A tiny pixel_error can select every level-0 tile in the
/// disk (π·(view_distance_m / tile_size_m)² tiles); the caller bounds that. More than 2^22 roots
/// (view distance far beyond the root size) throws.
LodCut select_lod(const LodView& view, const LodWorld& world, const LodCut* previous = nullptr, double hysteresis = 1.25);

/// What to draw this frame.
struct DrawnCut {
    /// Disjoint tiles, in the wanted cut's priority order (a stand-in takes the place of the
    /// first wanted tile it stands in for).
    std::vector<TileKey> tiles;
    /// Drawn tiles that touch (along an edge or at a corner) a drawn tile two or more levels
    /// coarser, after rebalancing with resident ancestors: their seam may crack (the viewer
    /// counts them in its stats). 0 whenever every tile of a select_lod cut is resident, since
    /// that cut is balanced.
    size_t cracks = 0;
    /// Wanted tiles with nothing drawn over them (not resident, no resident stand-in).
    size_t holes = 0;
};

/// Which tiles to draw now, given the wanted cut and which tiles are resident (built and
/// uploaded). `resident` is called on this thread only: once per wanted tile, once per ancestor
/// tried, and once per finer tile tried (the search stops at the first gap in a branch).
///
///  * A resident wanted tile is drawn.
///  * A wanted tile that is not resident, where resident finer tiles cover it completely (all
///    four children resident, or each covered so in turn), is drawn as those finer tiles: the
///    old detail stays up after a zoom-out until the coarse tile arrives.
///  * Otherwise its nearest resident ancestor stands in for it, and covers its whole area: every
///    wanted tile under that ancestor is hidden, resident or not. So a parent stays drawn until
///    all of its children are resident, then they replace it at once.
///  * Otherwise nothing is drawn there (a hole).
///  * A stand-in can put a coarse tile next to tiles two levels finer, which cannot be joined:
///    where the finer side's ancestor one level below the coarse tile is resident, it replaces
///    the drawn tiles under it (the viewer asks for the cut's parents too, so it often is).
/// Nested stand-ins resolve to the outermost. The result is disjoint; it is also the set to pass
/// as TileStreamer::update's `keep`, so nothing drawn is dropped before its replacement arrives.
/// Cost: O(wanted tiles · levels + resident tiles under non-resident wanted ones) calls of
/// `resident` and hash look-ups.
DrawnCut drawn_tiles(const LodCut& wanted, const std::function<bool(const TileKey&)>& resident);

} // namespace patchwork
