// Level-of-detail selection: the quadtree cut for a camera, and the tiles drawn while it loads.
//
// Sections:
//   1. Keys in hash sets
//   2. Input checks
//   3. Camera-relative geometry: boxes, distances, the frustum
//   4. select_lod: refine by error, balance, collect the leaves
//   5. drawn_tiles: stand-ins for tiles that are not resident yet
//
// The cut is a restricted quadtree in the sense of Von Herzen & Barr ("Accurate triangulations
// of deformed, intersecting surfaces", SIGGRAPH 1987): neighbours differ by at most one level.
// The split test is the screen-space error bound of Lindstrom et al. ("Real-time, continuous
// level of detail rendering of height fields", SIGGRAPH 1996) applied per tile to a bounding
// box, as in chunked LOD (Ulrich, "Rendering massive terrains using chunked level of detail
// control", SIGGRAPH 2002 course notes), whose "parent until the children are loaded" rule
// drawn_tiles follows.
#include "lod/lod_selection.hpp"

#include "patchwork/error.hpp"

#include <algorithm>
#include <cassert>
#include <cmath>
#include <cstdio>
#include <limits>
#include <numbers>
#include <string>
#include <unordered_set>

namespace patchwork {
namespace {

// -------------------------------------------------------------------------------------------
// 1. Keys in hash sets
// -------------------------------------------------------------------------------------------

struct KeyHash {
    size_t operator()(const TileKey& k) const noexcept {
        // Neighbouring keys differ in their low bits only; the splitmix64 finaliser spreads that
        // over the whole word so the table's buckets stay short.
        uint64_t h = static_cast<uint64_t>(k.x) * 0x9E3779B97F4A7C15ull ^ static_cast<uint64_t>(k.z) * 0xC2B2AE3D27D4EB4Full ^
                     static_cast<uint64_t>(k.level);
        h ^= h >> 30;
        h *= 0xBF58476D1CE4E5B9ull;
        h ^= h >> 27;
        h *= 0x94D049BB133111EBull;
        h ^= h >> 31;
        return static_cast<size_t>(h);
    }
};
using KeySet = std::unordered_set<TileKey, KeyHash>;

// -------------------------------------------------------------------------------------------
// 2. Input checks
// -------------------------------------------------------------------------------------------

std::string num(double v) {
    char buf[64];
    std::snprintf(buf, sizeof buf, "%g", v);
    return buf;
}

[[noreturn]] void bad(const std::string& what) { throw Error(what); }

// Far enough for any world the sample index (int64, tile_coord.hpp) can address, near enough
// that camera tile ± view distance stays exact in double and in int64.
constexpr double kMaxCameraTiles = 1125899906842624.0;  // 2^50

void check(const LodView& v, const LodWorld& w, double hysteresis) {
    for (int i = 0; i < 3; ++i)
        if (!std::isfinite(v.camera[i])) bad("view: camera." + std::string(1, "xyz"[i]) + " must be finite (got " + num(v.camera[i]) + ")");
    if (!std::isfinite(v.direction.x) || !std::isfinite(v.direction.y) || !std::isfinite(v.direction.z) ||
        (v.direction.x == 0 && v.direction.y == 0 && v.direction.z == 0))
        bad("view: direction must be finite and nonzero (got " + num(v.direction.x) + ", " + num(v.direction.y) + ", " + num(v.direction.z) + ")");
    if (!(v.fov_y_deg > 0 && v.fov_y_deg < 180)) bad("view: fov_y_deg must be in (0, 180) (got " + num(v.fov_y_deg) + ")");
    if (v.viewport_height_px <= 0) bad("view: viewport_height_px must be > 0 (got " + std::to_string(v.viewport_height_px) + ")");
    if (!(v.pixel_error > 0) || !std::isfinite(v.pixel_error)) bad("view: pixel_error must be > 0 (got " + num(v.pixel_error) + ")");
    if (!(v.full_detail_m >= 0) || !std::isfinite(v.full_detail_m)) bad("view: full_detail_m must be >= 0 (got " + num(v.full_detail_m) + ")");
    if (v.max_tiles < 1) bad("view: max_tiles must be >= 1");
    if (!(v.view_distance_m > 0) || !std::isfinite(v.view_distance_m))
        bad("view: view_distance_m must be > 0 and finite (got " + num(v.view_distance_m) + ")");
    if (!(v.aspect > 0) || !std::isfinite(v.aspect)) bad("view: aspect must be > 0 (got " + num(v.aspect) + ")");

    if (!(w.tile_size_m > 0) || !std::isfinite(w.tile_size_m)) bad("world: tile_size_m must be > 0 (got " + num(w.tile_size_m) + ")");
    if (w.max_level < 0 || w.max_level > kMaxLevel)
        bad("world: max_level must be in [0, " + std::to_string(kMaxLevel) + "] (got " + std::to_string(w.max_level) + ")");
    for (int l = 0; l <= kMaxLevel; ++l) {
        const double e = w.geometric_error_m[static_cast<size_t>(l)];
        const std::string name = "world: geometric_error_m[" + std::to_string(l) + "]";
        if (!(e >= 0) || !std::isfinite(e)) bad(name + " must be finite and >= 0 (got " + num(e) + ")");
        if (l > 0 && e < w.geometric_error_m[static_cast<size_t>(l - 1)])
            bad(name + " must be >= geometric_error_m[" + std::to_string(l - 1) + "] (got " + num(e) + " < " +
                num(w.geometric_error_m[static_cast<size_t>(l - 1)]) + "): coarser levels cannot be more accurate");
    }
    if (!std::isfinite(w.height_min_m) || !std::isfinite(w.height_max_m) || w.height_min_m > w.height_max_m)
        bad("world: height_min_m must be <= height_max_m, both finite (got " + num(w.height_min_m) + " and " + num(w.height_max_m) + ")");
    if (!(hysteresis >= 1) || !std::isfinite(hysteresis)) bad("select_lod: hysteresis must be >= 1 (got " + num(hysteresis) + ")");

    for (int i = 0; i < 3; i += 2)
        if (std::abs(v.camera[i]) / w.tile_size_m >= kMaxCameraTiles)
            bad("view: camera." + std::string(1, "xyz"[i]) + " must be within 2^50 tiles of the origin (got " + num(v.camera[i]) + " m)");
    if ((v.view_distance_m + w.tile_size_m) / w.tile_size_m >= kMaxCameraTiles)
        bad("view: view_distance_m is too large for this tile size (got " + num(v.view_distance_m) + ")");
}

// -------------------------------------------------------------------------------------------
// 3. Camera-relative geometry
// -------------------------------------------------------------------------------------------

// A tile's box relative to the camera, metres. y spans the world's height range.
struct Box {
    double x0, x1, y0, y1, z0, z1;
};

// Below this |direction.y| / |direction| the frustum keeps level horizontal edges; above it the
// right vector is ill-conditioned and a roll-proof square frustum is used (LodView's comment).
constexpr double kNearVertical = 0.999;

class Geometry {
public:
    Geometry(const LodView& v, const LodWorld& w) : size_(w.tile_size_m) {
        // Split the camera into an integer level-0 tile and an offset in [0, S): a box edge is
        // then (integer tiles) · S - offset, exact at any distance from the origin.
        const double tx = std::floor(v.camera.x / size_), tz = std::floor(v.camera.z / size_);
        cam_ix_ = static_cast<int64_t>(tx);
        cam_iz_ = static_cast<int64_t>(tz);
        off_x_ = v.camera.x - tx * size_;
        off_z_ = v.camera.z - tz * size_;
        y0_ = w.height_min_m - v.camera.y;
        y1_ = w.height_max_m - v.camera.y;
        view2_ = v.view_distance_m * v.view_distance_m;

        const double half = v.fov_y_deg * std::numbers::pi / 360.0;
        const double ty = std::tan(half);
        error_scale_ = static_cast<double>(v.viewport_height_px) / (2.0 * ty);

        const glm::dvec3 f = v.direction / std::sqrt(v.direction.x * v.direction.x + v.direction.y * v.direction.y + v.direction.z * v.direction.z);
        double th = ty * v.aspect, tv = ty;
        glm::dvec3 r, u;
        if (std::abs(f.y) < kNearVertical) {
            r = normalise({-f.z, 0.0, f.x});  // f × (0, 1, 0): level, to the right of f
        } else {
            r = normalise(glm::dvec3(1.0, 0.0, 0.0) - f * f.x);
            th = tv = std::hypot(th, tv);  // the square around the circle around every roll
        }
        u = {r.y * f.z - r.z * f.y, r.z * f.x - r.x * f.z, r.x * f.y - r.y * f.x};  // r × f
        // Inward normals of the side planes through the eye: n · p >= 0 inside.
        planes_[0] = f * th + r;  // left edge
        planes_[1] = f * th - r;  // right edge
        planes_[2] = f * tv + u;  // bottom edge
        planes_[3] = f * tv - u;  // top edge
    }

    Box box(const TileKey& k) const {
        const TileCoord c = k.first_level0();
        const double w = size_ * static_cast<double>(k.span());
        const double x0 = static_cast<double>(c.x - cam_ix_) * size_ - off_x_;
        const double z0 = static_cast<double>(c.z - cam_iz_) * size_ - off_z_;
        return {x0, x0 + w, y0_, y1_, z0, z0 + w};
    }

    // Whether the tile's nearest point in (x, z) is within the view distance.
    bool in_view_disk(const Box& b) const {
        const double dx = gap(b.x0, b.x1), dz = gap(b.z0, b.z1);
        return dx * dx + dz * dz <= view2_;
    }
    bool in_view_disk(const TileKey& k) const { return in_view_disk(box(k)); }

    static double distance(const Box& b) {
        const double dx = gap(b.x0, b.x1), dy = gap(b.y0, b.y1), dz = gap(b.z0, b.z1);
        return std::sqrt(dx * dx + dy * dy + dz * dz);
    }

    // Screen-space error in pixels of a tile with the given error bound at distance d > 0.
    double screen_error(double geometric_error_m, double d) const {
        return d > 0 ? geometric_error_m * error_scale_ / d : std::numeric_limits<double>::infinity();
    }

    // The box is outside when all of it lies behind one side plane. Conservative: a box beyond
    // a corner of the frustum but in front of every plane counts as visible.
    bool in_frustum(const Box& b) const {
        for (const glm::dvec3& n : planes_) {
            const double reach = std::max(n.x * b.x0, n.x * b.x1) + std::max(n.y * b.y0, n.y * b.y1) + std::max(n.z * b.z0, n.z * b.z1);
            if (reach < 0) return false;
        }
        return true;
    }

private:
    // Distance from 0 to the interval [lo, hi].
    static double gap(double lo, double hi) { return lo > 0 ? lo : (hi < 0 ? -hi : 0.0); }
    static glm::dvec3 normalise(glm::dvec3 v) { return v / std::sqrt(v.x * v.x + v.y * v.y + v.z * v.z); }

    double size_;
    int64_t cam_ix_, cam_iz_;
    double off_x_, off_z_, y0_, y1_, view2_, error_scale_;
    glm::dvec3 planes_[4];
};

// The eight same-level neighbours: edges first, then corners.
constexpr int kNeighbours[8][2] = {{-1, 0}, {1, 0}, {0, -1}, {0, 1}, {-1, -1}, {1, -1}, {-1, 1}, {1, 1}};

} // namespace

// -------------------------------------------------------------------------------------------
// 4. select_lod
// -------------------------------------------------------------------------------------------
//
// The tree is held as the set of split tiles, closed under "parent of": a tile is in the cut
// when its parent is split (or it is a root) and it is not split itself. Three passes:
//   refine   top-down from the roots, split what the error asks for;
//   balance  a split tile P needs each same-level neighbour Q to exist, i.e. Q's parent split:
//            then P's children meet nothing coarser than Q. Splitting Q's parent adds new
//            split tiles, which are checked in turn (a worklist) until nothing changes;
//   collect  walk the tree again and emit the leaves.
// Balancing the split set rather than the leaves needs no neighbour search: the neighbour's
// parent is computed, not looked for.

LodCut select_lod(const LodView& view, const LodWorld& world, const LodCut* previous, double hysteresis) {
    check(view, world, hysteresis);
    const Geometry geo(view, world);
    const int top = world.max_level;

    // Split in the previous cut = strict ancestor of one of its tiles. Walking up stops at the
    // first ancestor already known, so this costs about one insertion per split tile.
    KeySet was_split;
    if (previous) {
        was_split.reserve(previous->tiles.size());
        for (const LodTile& t : previous->tiles)
            for (TileKey a = t.key; a.level < kMaxLevel;) {
                a = a.parent();
                if (!was_split.insert(a).second) break;
            }
    }

    // Roots: the level-`top` tiles meeting the view disk's bounding square, then the disk.
    std::vector<TileKey> roots;
    {
        const double root_size = world.tile_size_m * static_cast<double>(int64_t{1} << top);
        const auto range = [&](double c, int64_t& lo, int64_t& hi) {
            lo = static_cast<int64_t>(std::floor((c - view.view_distance_m) / root_size));
            hi = static_cast<int64_t>(std::floor((c + view.view_distance_m) / root_size));
        };
        int64_t x0, x1, z0, z1;
        range(view.camera.x, x0, x1);
        range(view.camera.z, z0, z1);
        // Floor of a far coordinate can land one root off; widen by one and let the disk decide.
        --x0, ++x1, --z0, ++z1;
        if (static_cast<double>(x1 - x0 + 1) * static_cast<double>(z1 - z0 + 1) > 1 << 22)
            bad("view: view_distance_m " + num(view.view_distance_m) + " needs more than 2^22 roots at max_level " + std::to_string(top) +
                ": raise world.max_level or lower the view distance");
        for (int64_t z = z0; z <= z1; ++z)
            for (int64_t x = x0; x <= x1; ++x)
                if (TileKey k{top, x, z}; geo.in_view_disk(k)) roots.push_back(k);
    }

    // Refine.
    KeySet split;
    split.reserve(1024);
    const double fine_bound = view.pixel_error, keep_bound = view.pixel_error / hysteresis;
    std::vector<TileKey> stack(roots.begin(), roots.end());
    while (!stack.empty()) {
        const TileKey k = stack.back();
        stack.pop_back();
        if (k.level == 0) continue;
        const Box b = geo.box(k);
        if (!geo.in_frustum(b)) continue;  // off screen: only balance refines it
        const double d = Geometry::distance(b);
        bool want;
        if (d == 0) {
            want = true;  // camera inside the box: no finite distance bounds the error
        } else if (d < (was_split.count(k) ? view.full_detail_m * hysteresis : view.full_detail_m)) {
            want = true;  // near enough for the level-0 objects
        } else {
            const double e = geo.screen_error(world.geometric_error_m[static_cast<size_t>(k.level)], d);
            want = was_split.count(k) ? e >= keep_bound : e > fine_bound;
        }
        if (!want) continue;
        split.insert(k);
        if (split.size() > view.max_tiles)
            bad("view: the cut needs more than " + std::to_string(view.max_tiles) + " tiles (raise pixel_error or lower view_distance_m)");
        for (int c = 0; c < 4; ++c)
            if (const TileKey ch = k.child(c); geo.in_view_disk(ch)) stack.push_back(ch);
    }

    // Balance.
    LodCut cut;
    std::vector<TileKey> work(split.begin(), split.end());
    while (!work.empty()) {
        const TileKey p = work.back();
        work.pop_back();
        if (p.level >= top) continue;  // its neighbours are roots, present whenever in the disk
        for (const auto& d : kNeighbours) {
            const TileKey q{p.level, p.x + d[0], p.z + d[1]};
            if (!geo.in_view_disk(q)) continue;  // left out of the cut: nothing to meet
            for (TileKey a = q.parent(); a.level <= top; a = a.parent()) {
                if (!split.insert(a).second) break;  // already split, and so are its ancestors
                work.push_back(a);
                ++cut.balance_splits;
            }
        }
    }

    // Collect the leaves.
    stack.assign(roots.begin(), roots.end());
    while (!stack.empty()) {
        const TileKey k = stack.back();
        stack.pop_back();
        if (split.count(k)) {
            for (int c = 0; c < 4; ++c)
                if (const TileKey ch = k.child(c); geo.in_view_disk(ch)) stack.push_back(ch);
            continue;
        }
        const Box b = geo.box(k);
        LodTile t;
        t.key = k;
        t.visible = geo.in_frustum(b);
        t.distance_m = Geometry::distance(b);
        t.screen_error_px = geo.screen_error(world.geometric_error_m[static_cast<size_t>(k.level)], t.distance_m);
        cut.tiles.push_back(t);
    }
    std::sort(cut.tiles.begin(), cut.tiles.end(), [](const LodTile& a, const LodTile& b) {
        if (a.visible != b.visible) return a.visible;
        if (a.distance_m != b.distance_m) return a.distance_m < b.distance_m;
        return a.key < b.key;
    });
    return cut;
}

// -------------------------------------------------------------------------------------------
// 5. drawn_tiles
// -------------------------------------------------------------------------------------------

namespace {

// Appends to `out` resident tiles that tile `k` exactly, coarsest first; false (and `out` as it
// was) when some part of `k` has none. A branch with nothing resident fails down its chain of
// first children (at most k.level calls), so the cost is bounded by levels plus the resident
// tiles under `k`.
bool finer_cover(const TileKey& k, const std::function<bool(const TileKey&)>& resident, std::vector<TileKey>& out) {
    if (k.level == 0) return false;
    const size_t mark = out.size();
    for (int c = 0; c < 4; ++c) {
        const TileKey ch = k.child(c);
        if (resident(ch)) {
            out.push_back(ch);
        } else if (!finer_cover(ch, resident, out)) {
            out.resize(mark);
            return false;
        }
    }
    return true;
}

} // namespace

DrawnCut drawn_tiles(const LodCut& wanted, const std::function<bool(const TileKey&)>& resident) {
    // Each wanted tile resolves to a run of `direct` tiles (itself or its finer cover) or to a
    // stand-in ancestor, or to nothing.
    struct Resolution {
        size_t begin = 0, end = 0;  // in direct
        bool by_ancestor = false;
        TileKey ancestor;
    };
    std::vector<TileKey> direct;
    std::vector<Resolution> res(wanted.tiles.size());
    KeySet stand_ins;
    DrawnCut out;
    for (size_t i = 0; i < wanted.tiles.size(); ++i) {
        const TileKey w = wanted.tiles[i].key;
        Resolution& r = res[i];
        r.begin = direct.size();
        if (resident(w)) {
            direct.push_back(w);
        } else if (!finer_cover(w, resident, direct)) {
            for (TileKey a = w; a.level < kMaxLevel;) {
                a = a.parent();
                if (resident(a)) {
                    r.by_ancestor = true;
                    r.ancestor = a;
                    stand_ins.insert(a);
                    break;
                }
            }
            if (!r.by_ancestor) ++out.holes;
        }
        r.end = direct.size();
    }

    // A tile under a stand-in is hidden: the stand-in covers its whole area. Checking against
    // every stand-in (not only the outermost) is the same, since an inner stand-in's own
    // outer one is an ancestor of everything under it too.
    const auto hidden = [&](const TileKey& k) {
        if (stand_ins.empty()) return false;
        for (TileKey a = k; a.level < kMaxLevel;) {
            a = a.parent();
            if (stand_ins.count(a)) return true;
        }
        return false;
    };
    KeySet drawn;
    drawn.reserve(direct.size() + stand_ins.size());
    const auto emit = [&](const TileKey& k) {
        if (!hidden(k) && drawn.insert(k).second) out.tiles.push_back(k);
    };
    for (const Resolution& r : res) {
        if (r.by_ancestor) emit(r.ancestor);
        for (size_t j = r.begin; j < r.end; ++j) emit(direct[j]);
    }

    // Balance what a stand-in broke: a drawn tile touching (along an edge or at a corner) a
    // drawn tile two or more levels coarser would crack, because a tile carries the heights of
    // the next coarser level only. Where the finer side's ancestor one level below the coarse
    // tile is resident, it replaces every drawn tile under it; repeat until nothing changes.
    // What still touches two levels away counts as a crack.
    const auto coarser_neighbour = [&](const TileKey& t) {
        int worst = -1;
        for (const auto& d : kNeighbours) {
            const TileKey n{t.level, t.x + d[0], t.z + d[1]};
            for (int l = t.level + 1; l <= kMaxLevel; ++l)
                if (drawn.count(n.ancestor(l))) {
                    worst = std::max(worst, l);
                    break;  // drawn tiles are disjoint: no other ancestor of n is drawn
                }
        }
        return worst;
    };
    for (bool changed = true; changed;) {
        changed = false;
        for (size_t i = 0; i < out.tiles.size() && !changed; ++i) {
            const TileKey t = out.tiles[i];
            const int c = coarser_neighbour(t);
            if (c < t.level + 2) continue;
            const TileKey a = t.ancestor(c - 1);
            if (!resident(a)) continue;
            // a replaces the drawn tiles under it, at the place of the first of them.
            size_t at = out.tiles.size();
            std::vector<TileKey> kept;
            kept.reserve(out.tiles.size());
            for (const TileKey& k : out.tiles) {
                if (k.level < a.level && k.ancestor(a.level) == a) {
                    drawn.erase(k);
                    if (at == out.tiles.size()) at = kept.size();
                    continue;
                }
                kept.push_back(k);
            }
            kept.insert(kept.begin() + static_cast<std::ptrdiff_t>(std::min(at, kept.size())), a);
            drawn.insert(a);
            out.tiles.swap(kept);
            changed = true;
        }
    }
    for (const TileKey& t : out.tiles)
        if (coarser_neighbour(t) >= t.level + 2) ++out.cracks;
    return out;
}

} // namespace patchwork
