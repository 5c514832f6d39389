// Level-of-detail selection: the cut is a balanced disjoint cover of the view disk, refined to
// the pixel bound, stable under a wobbling camera; drawn_tiles keeps a parent up until its
// children are resident.
#include "lod/lod_selection.hpp"

#include "patchwork/error.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <functional>
#include <numbers>
#include <set>
#include <string>
#include <vector>

using namespace patchwork;

namespace {

// The brief's reference scene: 256 m tiles, 0.5 m · 2^L error, heights -30..600 m, 1280 × 720,
// fov 60°, 2 px, 30 km, a camera 300 m up looking at the horizon.
LodView horizon_view(glm::dvec3 camera = {100.0, 300.0, 50.0}) {
    LodView v;
    v.camera = camera;
    v.direction = {1.0, 0.0, 0.3};
    v.fov_y_deg = 60.0;
    v.viewport_height_px = 720;
    v.aspect = 1280.0 / 720.0;
    v.pixel_error = 2.0;
    v.view_distance_m = 30000.0;
    return v;
}

std::set<TileKey> key_set(const LodCut& cut) {
    std::set<TileKey> s;
    for (const LodTile& t : cut.tiles) s.insert(t.key);
    return s;
}

// Distance in (x, z) from the camera to the nearest point of a level-0 tile, computed from its
// own corner so this check does not share the selection's arithmetic.
double level0_gap(int64_t x, int64_t z, const LodView& v, double s) {
    const auto gap = [](double lo, double hi, double c) { return c < lo ? lo - c : (c > hi ? c - hi : 0.0); };
    const double x0 = static_cast<double>(x) * s, z0 = static_cast<double>(z) * s;
    return std::hypot(gap(x0, x0 + s, v.camera.x), gap(z0, z0 + s, v.camera.z));
}

// Marks every level-0 tile of the window around the view disk with the number of cut tiles
// over it: 1 inside the disk, at most 1 outside. Every cut tile must meet the disk.
void expect_disjoint_cover(const LodCut& cut, const LodView& v, const LodWorld& w) {
    const double s = w.tile_size_m;
    const int64_t x0 = static_cast<int64_t>(std::floor((v.camera.x - v.view_distance_m) / s)) - 1;
    const int64_t z0 = static_cast<int64_t>(std::floor((v.camera.z - v.view_distance_m) / s)) - 1;
    const int64_t n = static_cast<int64_t>(std::ceil(2 * v.view_distance_m / s)) + 3;
    std::vector<int> count(static_cast<size_t>(n * n), 0);
    for (const LodTile& t : cut.tiles) {
        const TileCoord a = t.key.first_level0();
        bool meets_disk = false;
        for (int64_t z = std::max(a.z, z0); z < std::min(a.z + t.key.span(), z0 + n); ++z)
            for (int64_t x = std::max(a.x, x0); x < std::min(a.x + t.key.span(), x0 + n); ++x) {
                ++count[static_cast<size_t>((z - z0) * n + (x - x0))];
                meets_disk |= level0_gap(x, z, v, s) <= v.view_distance_m;
            }
        EXPECT_TRUE(meets_disk) << "tile L" << t.key.level << " (" << t.key.x << ", " << t.key.z << ") lies wholly beyond the view distance";
    }
    int missing = 0, doubled = 0;
    for (int64_t z = 0; z < n; ++z)
        for (int64_t x = 0; x < n; ++x) {
            const int c = count[static_cast<size_t>(z * n + x)];
            doubled += c > 1;
            missing += c == 0 && level0_gap(x0 + x, z0 + z, v, s) <= v.view_distance_m;
        }
    EXPECT_EQ(doubled, 0) << "level-0 tiles under two cut tiles";
    EXPECT_EQ(missing, 0) << "level-0 tiles within the view distance under no cut tile";
}

// The cut tile containing a level-0 tile, if any.
bool containing(const std::set<TileKey>& cut, int64_t x, int64_t z, TileKey& out) {
    for (int l = 0; l <= kMaxLevel; ++l) {
        const TileKey k = TileKey{0, x, z}.ancestor(l);
        if (cut.count(k)) return out = k, true;
    }
    return false;
}

// Walks the ring of level-0 tiles just outside each cut tile (edges and corners) and checks
// whatever cut tile lies there is within one level.
void expect_balanced(const LodCut& cut) {
    const std::set<TileKey> keys = key_set(cut);
    int worst = 0;
    for (const LodTile& t : cut.tiles) {
        const TileCoord a = t.key.first_level0();
        const int64_t span = t.key.span();
        const auto look = [&](int64_t x, int64_t z) {
            TileKey n;
            if (containing(keys, x, z, n)) worst = std::max(worst, std::abs(n.level - t.key.level));
        };
        for (int64_t i = -1; i <= span; ++i) {
            look(a.x + i, a.z - 1);
            look(a.x + i, a.z + span);
            look(a.x - 1, a.z + i);
            look(a.x + span, a.z + i);
        }
    }
    EXPECT_LE(worst, 1) << "touching tiles more than one level apart";
}

int level_count(const LodCut& cut) {
    std::set<int> levels;
    for (const LodTile& t : cut.tiles) levels.insert(t.key.level);
    return static_cast<int>(levels.size());
}

// Expects `f` to throw patchwork::Error whose message names `field`.
void expect_error_naming(const std::function<void()>& f, const std::string& field) {
    try {
        f();
        ADD_FAILURE() << "no error for a bad " << field;
    } catch (const Error& e) {
        EXPECT_NE(std::string(e.what()).find(field), std::string::npos) << "message \"" << e.what() << "\" does not name " << field;
    }
}

} // namespace

// ---------------------------------------------------------------------------------------------
// select_lod
// ---------------------------------------------------------------------------------------------

TEST(LodSelection, TheCutIsADisjointCoverOfTheViewDiskNearTheOrigin) {
    const LodWorld w;
    for (const glm::dvec3 dir : {glm::dvec3{1, 0, 0.3}, glm::dvec3{-0.2, -1, 0.1}, glm::dvec3{0, 0.5, -1}}) {
        LodView v = horizon_view();
        v.direction = dir;
        expect_disjoint_cover(select_lod(v, w), v, w);
    }
    // A small view distance that ends mid-tile, and a camera on a tile corner.
    LodView v = horizon_view({-512.0, 40.0, 768.0});
    v.view_distance_m = 1000.0;
    expect_disjoint_cover(select_lod(v, w), v, w);
}

TEST(LodSelection, FarFromTheOriginTheCutIsTheSameShiftedByWholeTiles) {
    // Level-0 tile 2^31 along x and -2^31 along z: 5.5e11 m out. 2^31 is a multiple of the
    // root span (2^12), so the cut must be the origin's one, key for key, bit for bit.
    const LodWorld w;
    const int64_t far = int64_t{1} << 31;
    const LodView near_view = horizon_view({100.0, 300.0, 50.0});
    const LodView far_view = horizon_view({static_cast<double>(far) * 256.0 + 100.0, 300.0, -static_cast<double>(far) * 256.0 + 50.0});
    const LodCut a = select_lod(near_view, w), b = select_lod(far_view, w);
    expect_disjoint_cover(b, far_view, w);
    expect_balanced(b);
    ASSERT_EQ(a.tiles.size(), b.tiles.size());
    for (size_t i = 0; i < a.tiles.size(); ++i) {
        const LodTile& p = a.tiles[i];
        const LodTile& q = b.tiles[i];
        EXPECT_EQ(q.key, (TileKey{p.key.level, p.key.x + (far >> p.key.level), p.key.z - (far >> p.key.level)}));
        EXPECT_EQ(q.visible, p.visible);
        EXPECT_EQ(q.distance_m, p.distance_m);
        EXPECT_EQ(q.screen_error_px, p.screen_error_px);
    }
}

TEST(LodSelection, TouchingTilesAreWithinOneLevel) {
    const LodWorld w;
    for (const glm::dvec3 cam : {glm::dvec3{100, 300, 50}, glm::dvec3{-3000, 20, 9000}, glm::dvec3{0, 2500, 0}})
        for (const glm::dvec3 dir : {glm::dvec3{1, 0, 0.3}, glm::dvec3{0, -1, 0}, glm::dvec3{-1, -0.4, -1}}) {
            LodView v = horizon_view(cam);
            v.direction = dir;
            const LodCut cut = select_lod(v, w);
            expect_balanced(cut);
        }
}

TEST(LodSelection, From300mTheHorizonCutHasFourLevelsAtMost600TilesAndReaches30km) {
    const LodWorld w;
    const LodView v = horizon_view();
    const LodCut cut = select_lod(v, w);
    EXPECT_GE(level_count(cut), 4);
    EXPECT_LE(cut.tiles.size(), 600u);
    double farthest = 0;
    for (const LodTile& t : cut.tiles) {
        const TileCoord a = t.key.first_level0();
        const double s = w.tile_size_m * static_cast<double>(t.key.span());
        const double x0 = static_cast<double>(a.x) * w.tile_size_m, z0 = static_cast<double>(a.z) * w.tile_size_m;
        const double dx = std::max(std::abs(x0 - v.camera.x), std::abs(x0 + s - v.camera.x));
        const double dz = std::max(std::abs(z0 - v.camera.z), std::abs(z0 + s - v.camera.z));
        farthest = std::max(farthest, std::hypot(dx, dz));
    }
    EXPECT_GE(farthest, 30000.0);
    expect_disjoint_cover(cut, v, w);
    // The camera stands in the height range, so its own tile is level 0, visible, at distance 0.
    const LodTile& first = cut.tiles.front();
    EXPECT_EQ(first.key, (TileKey{0, 0, 0}));
    EXPECT_TRUE(first.visible);
    EXPECT_EQ(first.distance_m, 0.0);
}

TEST(LodSelection, VisibleTilesMeetThePixelBoundAndComeFirstNearestFirst) {
    const LodWorld w;
    const LodView v = horizon_view();
    const LodCut cut = select_lod(v, w);
    bool seen_hidden = false;
    double last = 0;
    for (const LodTile& t : cut.tiles) {
        if (t.visible) {
            EXPECT_FALSE(seen_hidden) << "a visible tile after a hidden one";
            if (t.key.level > 0) {
                EXPECT_LE(t.screen_error_px, v.pixel_error);
            }
            EXPECT_GE(t.distance_m, last);
            last = t.distance_m;
        } else {
            if (!seen_hidden) last = 0;
            seen_hidden = true;
            EXPECT_GE(t.distance_m, last);
            last = t.distance_m;
        }
    }
    EXPECT_TRUE(seen_hidden) << "the tiles behind the camera should be in the cut, not visible";
}

TEST(LodSelection, VisibilityIsTheBoxAgainstTheFourSidePlanesWithTheAspect) {
    // Sample each tile's box on a 9 × 3 × 9 lattice and project: no sample of a hidden tile may
    // land in the viewport. A wide and a narrow aspect, looking level and looking down.
    const LodWorld w;
    for (const double aspect : {16.0 / 9.0, 0.5})
        for (const glm::dvec3 dir : {glm::dvec3{1, 0, 0.3}, glm::dvec3{0.3, -0.8, 1}}) {
            LodView v = horizon_view();
            v.aspect = aspect;
            v.direction = dir;
            const LodCut cut = select_lod(v, w);
            const glm::dvec3 f = dir / std::sqrt(dir.x * dir.x + dir.y * dir.y + dir.z * dir.z);
            glm::dvec3 r{-f.z, 0.0, f.x};
            r /= std::sqrt(r.x * r.x + r.z * r.z);
            const glm::dvec3 u{r.y * f.z - r.z * f.y, r.z * f.x - r.x * f.z, r.x * f.y - r.y * f.x};
            const double ty = std::tan(v.fov_y_deg * std::numbers::pi / 360.0), tx = ty * v.aspect;
            size_t hidden = 0;
            for (const LodTile& t : cut.tiles) {
                hidden += !t.visible;
                const TileCoord a = t.key.first_level0();
                const double s = w.tile_size_m * static_cast<double>(t.key.span());
                bool inside_each_plane[4] = {false, false, false, false};
                for (int i = 0; i <= 8; ++i)
                    for (int j = 0; j <= 2; ++j)
                        for (int k = 0; k <= 8; ++k) {
                            const glm::dvec3 p{static_cast<double>(a.x) * w.tile_size_m + s * i / 8.0 - v.camera.x,
                                               w.height_min_m + (w.height_max_m - w.height_min_m) * j / 2.0 - v.camera.y,
                                               static_cast<double>(a.z) * w.tile_size_m + s * k / 8.0 - v.camera.z};
                            const double pf = p.x * f.x + p.y * f.y + p.z * f.z;
                            const double pr = p.x * r.x + p.y * r.y + p.z * r.z;
                            const double pu = p.x * u.x + p.y * u.y + p.z * u.z;
                            if (!t.visible) {
                                EXPECT_FALSE(pf > 0 && std::abs(pr) < tx * pf * 0.999 && std::abs(pu) < ty * pf * 0.999)
                                    << "hidden tile L" << t.key.level << " (" << t.key.x << ", " << t.key.z << ") is in view";
                            }
                            const double slack = 1e-9 * (std::abs(pf) + 1);
                            inside_each_plane[0] |= pr >= -tx * pf - slack;
                            inside_each_plane[1] |= pr <= tx * pf + slack;
                            inside_each_plane[2] |= pu >= -ty * pf - slack;
                            inside_each_plane[3] |= pu <= ty * pf + slack;
                        }
                // The test is per plane and exact there (the box's corners are samples): a
                // visible tile reaches inside each of the four planes.
                if (t.visible) {
                    for (bool in : inside_each_plane)
                        EXPECT_TRUE(in) << "visible tile L" << t.key.level << " (" << t.key.x << ", " << t.key.z << ") is beyond a side plane";
                }
            }
            EXPECT_GT(hidden, 0u);
        }
}

TEST(LodSelection, HiddenTilesAreNotRefinedForErrorOnlyForBalance) {
    const LodWorld w;
    LodView ahead = horizon_view();
    const LodCut a = select_lod(ahead, w);
    // Behind the camera some tiles are coarser than the pixel bound would allow on screen...
    size_t coarse_hidden = 0;
    for (const LodTile& t : a.tiles) coarse_hidden += !t.visible && t.screen_error_px > ahead.pixel_error;
    EXPECT_GT(coarse_hidden, 0u);
    // ...and turning round swaps which half is refined.
    LodView behind = ahead;
    behind.direction = -ahead.direction;
    const LodCut b = select_lod(behind, w);
    EXPECT_NE(key_set(a), key_set(b));
    for (const LodTile& t : b.tiles)
        if (t.visible && t.key.level > 0) {
            EXPECT_LE(t.screen_error_px, behind.pixel_error);
        }
}

TEST(LodSelection, AWobblingCameraAtASplitThresholdDoesNotFlicker) {
    // Walk the camera along x until the plain cut (no previous) changes because a visible
    // tile's error crosses the bound, bisect that step down to 1e-6 m, then wobble across it.
    const LodWorld w;
    const auto at = [](double x) { return horizon_view({x, 300.0, 50.0}); };
    const auto visible_differs_by_error = [&](const LodCut& a, const LodCut& b) {
        // Every tile in one cut and not the other is visible in its cut: the change is a split
        // or merge for error, not the frustum sweeping over a tile.
        const std::set<TileKey> ka = key_set(a), kb = key_set(b);
        if (ka == kb) return false;
        for (const LodCut* c : {&a, &b})
            for (const LodTile& t : c->tiles)
                if ((!ka.count(t.key) || !kb.count(t.key)) && !t.visible) return false;
        return true;
    };
    double lo = -1, hi = -1;
    for (double x = 0; x < 4000 && lo < 0; x += 1.0)
        if (visible_differs_by_error(select_lod(at(x), w), select_lod(at(x + 1.0), w))) lo = x, hi = x + 1.0;
    ASSERT_GE(lo, 0) << "no error threshold found along the walk";
    while (hi - lo > 1e-6) {
        const double mid = 0.5 * (lo + hi);
        (key_set(select_lod(at(mid), w)) == key_set(select_lod(at(lo), w)) ? lo : hi) = mid;
    }
    ASSERT_NE(key_set(select_lod(at(lo), w)), key_set(select_lod(at(hi), w)));

    // With hysteresis: after the first crossing, back and forth changes nothing.
    LodCut cut = select_lod(at(lo), w);
    cut = select_lod(at(hi), w, &cut);
    const std::set<TileKey> settled = key_set(cut);
    for (int i = 0; i < 6; ++i) {
        cut = select_lod(at(i % 2 == 0 ? lo : hi), w, &cut);
        EXPECT_EQ(key_set(cut), settled) << "wobble " << i;
    }
    // Without it (hysteresis 1), the same wobble flips the cut every step.
    LodCut plain = select_lod(at(lo), w);
    const LodCut flipped = select_lod(at(hi), w, &plain, 1.0);
    EXPECT_NE(key_set(flipped), key_set(plain));
    EXPECT_EQ(key_set(select_lod(at(lo), w, &flipped, 1.0)), key_set(plain));
}

TEST(LodSelection, BadInputThrowsAnErrorNamingTheField) {
    const LodWorld good_world;
    const LodView good_view = horizon_view();
    const auto with_view = [&](const std::function<void(LodView&)>& edit) {
        return [&, edit] {
            LodView v = good_view;
            edit(v);
            select_lod(v, good_world);
        };
    };
    const auto with_world = [&](const std::function<void(LodWorld&)>& edit) {
        return [&, edit] {
            LodWorld w = good_world;
            edit(w);
            select_lod(good_view, w);
        };
    };
    expect_error_naming(with_view([](LodView& v) { v.viewport_height_px = 0; }), "viewport_height_px");
    expect_error_naming(with_view([](LodView& v) { v.fov_y_deg = 180; }), "fov_y_deg");
    expect_error_naming(with_view([](LodView& v) { v.fov_y_deg = 0; }), "fov_y_deg");
    expect_error_naming(with_view([](LodView& v) { v.pixel_error = 0; }), "pixel_error");
    expect_error_naming(with_view([](LodView& v) { v.pixel_error = std::nan(""); }), "pixel_error");
    expect_error_naming(with_view([](LodView& v) { v.view_distance_m = -1; }), "view_distance_m");
    expect_error_naming(with_view([](LodView& v) { v.aspect = 0; }), "aspect");
    expect_error_naming(with_view([](LodView& v) { v.direction = {0, 0, 0}; }), "direction");
    expect_error_naming(with_view([](LodView& v) { v.camera.y = INFINITY; }), "camera.y");
    expect_error_naming(with_view([](LodView& v) { v.camera.x = 1e30; }), "camera.x");
    expect_error_naming(with_world([](LodWorld& w) { w.tile_size_m = 0; }), "tile_size_m");
    expect_error_naming(with_world([](LodWorld& w) { w.max_level = kMaxLevel + 1; }), "max_level");
    expect_error_naming(with_world([](LodWorld& w) { w.max_level = -1; }), "max_level");
    expect_error_naming(with_world([](LodWorld& w) { w.geometric_error_m[5] = 0.1; }), "geometric_error_m[5]");
    expect_error_naming(with_world([](LodWorld& w) { w.geometric_error_m[0] = -1; }), "geometric_error_m[0]");
    expect_error_naming(with_world([](LodWorld& w) { w.height_min_m = 700; }), "height_min_m");
    expect_error_naming([&] { select_lod(good_view, good_world, nullptr, 0.5); }, "hysteresis");
    EXPECT_NO_THROW(select_lod(good_view, good_world));
}

// ---------------------------------------------------------------------------------------------
// drawn_tiles
// ---------------------------------------------------------------------------------------------

namespace {

LodCut cut_of(std::initializer_list<TileKey> keys) {
    LodCut c;
    for (const TileKey& k : keys) c.tiles.push_back({k, true, 0.0, 0.0});
    return c;
}

std::function<bool(const TileKey&)> resident_in(const std::set<TileKey>& s) {
    return [&s](const TileKey& k) { return s.count(k) > 0; };
}

std::set<TileKey> as_set(const std::vector<TileKey>& v) { return {v.begin(), v.end()}; }

// Quadtree tiles overlap exactly when one is an ancestor of (or equal to) the other.
void expect_disjoint(const std::vector<TileKey>& tiles) {
    const std::set<TileKey> s = as_set(tiles);
    EXPECT_EQ(s.size(), tiles.size()) << "a tile drawn twice";
    for (const TileKey& t : tiles)
        for (int l = t.level + 1; l <= kMaxLevel; ++l) EXPECT_FALSE(s.count(t.ancestor(l))) << "drawn inside a drawn ancestor";
}

} // namespace

//   P = L2 (0, 0):   +----+----+        children c0..c3 at L1, k&1 along x, k>>1 along z
//                    | c2 | c3 |
//                    +----+----+
//                    | c0 | c1 |
//                    +----+----+
TEST(DrawnTiles, AParentStaysDrawnUntilAllFourChildrenAreResident) {
    const TileKey p{2, 0, 0};
    const LodCut wanted = cut_of({p.child(0), p.child(1), p.child(2), p.child(3)});
    std::set<TileKey> resident{p, p.child(0), p.child(1), p.child(2)};
    DrawnCut d = drawn_tiles(wanted, resident_in(resident));
    EXPECT_EQ(d.tiles, std::vector<TileKey>{p}) << "three of four children are not enough";
    EXPECT_EQ(d.holes, 0u);
    resident.insert(p.child(3));
    d = drawn_tiles(wanted, resident_in(resident));
    EXPECT_EQ(as_set(d.tiles), (std::set<TileKey>{p.child(0), p.child(1), p.child(2), p.child(3)}));
    EXPECT_EQ(d.cracks, 0u);
}

TEST(DrawnTiles, AStandInAncestorHidesEveryWantedTileUnderIt) {
    // Under P the cut goes two levels down in c0; one grandchild is missing; the nearest
    // resident ancestor of it is P (c0 is not resident), so P covers everything.
    const TileKey p{2, 0, 0};
    const TileKey c0 = p.child(0);
    const LodCut wanted = cut_of({c0.child(0), c0.child(1), c0.child(2), c0.child(3), p.child(1), p.child(2), p.child(3)});
    std::set<TileKey> resident{p, c0.child(0), c0.child(1), c0.child(2), p.child(1), p.child(2), p.child(3)};
    DrawnCut d = drawn_tiles(wanted, resident_in(resident));
    EXPECT_EQ(d.tiles, std::vector<TileKey>{p});
    // With c0 resident it stands in for its missing child instead, and P's other children show.
    resident.insert(c0);
    d = drawn_tiles(wanted, resident_in(resident));
    EXPECT_EQ(as_set(d.tiles), (std::set<TileKey>{c0, p.child(1), p.child(2), p.child(3)}));
    expect_disjoint(d.tiles);
}

TEST(DrawnTiles, AfterAZoomOutResidentFinerTilesStayUntilTheCoarseTileArrives) {
    const TileKey p{2, 4, -3};
    const LodCut wanted = cut_of({p});
    const TileKey c3 = p.child(3);
    // All four children resident: they are drawn.
    std::set<TileKey> resident{p.child(0), p.child(1), p.child(2), c3};
    EXPECT_EQ(as_set(drawn_tiles(wanted, resident_in(resident)).tiles), resident);
    // c3 gone but its four children resident: the cover is complete one level deeper.
    resident.erase(c3);
    for (int k = 0; k < 4; ++k) resident.insert(c3.child(k));
    DrawnCut d = drawn_tiles(wanted, resident_in(resident));
    EXPECT_EQ(as_set(d.tiles), resident);
    EXPECT_EQ(d.holes, 0u);
    // One grandchild missing: the cover is incomplete, nothing is drawn (a hole)...
    resident.erase(c3.child(2));
    d = drawn_tiles(wanted, resident_in(resident));
    EXPECT_TRUE(d.tiles.empty());
    EXPECT_EQ(d.holes, 1u);
    // ...unless an ancestor of P is resident.
    resident.insert(p.ancestor(4));
    d = drawn_tiles(wanted, resident_in(resident));
    EXPECT_EQ(d.tiles, std::vector<TileKey>{p.ancestor(4)});
    // The coarse tile itself, once resident, replaces everything.
    resident.insert(p);
    EXPECT_EQ(drawn_tiles(wanted, resident_in(resident)).tiles, std::vector<TileKey>{p});
}

TEST(DrawnTiles, NothingResidentDrawsNothingAndCountsHoles) {
    const LodCut wanted = cut_of({{0, 0, 0}, {0, 1, 0}, {1, 1, 0}});
    const std::set<TileKey> none;
    const DrawnCut d = drawn_tiles(wanted, resident_in(none));
    EXPECT_TRUE(d.tiles.empty());
    EXPECT_EQ(d.holes, 3u);
}

//   level-0 x:   0   1   2   3   4
//              +-------+-------+---+   z 0..3: the four L1 children of (2, 0, 0) on the
//              | L1    | L1    | 0 |   left, a column of level-0 tiles at x = 4 on the right.
//              +-------+-------+---+   With (1, 1, 0) missing, the L2 stand-in touches the
//              | L1    | L1 ✗  | 0 |   level-0 column along 4 level-0 edges: 4 cracks.
//              +-------+-------+---+
TEST(DrawnTiles, AStandInTwoLevelsCoarserThanItsNeighbourCountsAsACrack) {
    const TileKey p{2, 0, 0};
    const LodCut wanted = cut_of({p.child(0), p.child(1), p.child(2), p.child(3), {0, 4, 0}, {0, 4, 1}, {0, 4, 2}, {0, 4, 3}});
    std::set<TileKey> resident{p, p.child(0), p.child(2), p.child(3), {0, 4, 0}, {0, 4, 1}, {0, 4, 2}, {0, 4, 3}};
    DrawnCut d = drawn_tiles(wanted, resident_in(resident));
    EXPECT_EQ(as_set(d.tiles), (std::set<TileKey>{p, {0, 4, 0}, {0, 4, 1}, {0, 4, 2}, {0, 4, 3}}));
    EXPECT_EQ(d.cracks, 4u);
    resident.insert(p.child(1));
    d = drawn_tiles(wanted, resident_in(resident));
    EXPECT_EQ(d.cracks, 0u) << "the wanted cut is balanced";
    EXPECT_EQ(d.tiles.size(), 8u);
}

TEST(DrawnTiles, ARealCutWithPartialResidencyIsDrawnDisjointly) {
    // Residency by a fixed pseudo-random rule over the cut, its parents and its children.
    const LodWorld w;
    const LodView v = horizon_view();
    const LodCut cut = select_lod(v, w);
    const auto coin = [](const TileKey& k, uint64_t salt) {
        uint64_t h = static_cast<uint64_t>(k.x) * 0x9E3779B97F4A7C15ull ^ static_cast<uint64_t>(k.z) * 0xC2B2AE3D27D4EB4Full ^
                     static_cast<uint64_t>(k.level) * 0x165667B19E3779F9ull ^ salt;
        h ^= h >> 29;
        h *= 0xBF58476D1CE4E5B9ull;
        h ^= h >> 32;
        return (h & 3) != 0;  // 3 in 4
    };
    for (uint64_t salt = 0; salt < 8; ++salt) {
        std::set<TileKey> resident;
        for (const LodTile& t : cut.tiles) {
            if (coin(t.key, salt)) resident.insert(t.key);
            if (t.key.level < kMaxLevel && coin(t.key.parent(), salt + 100)) resident.insert(t.key.parent());
            if (t.key.level > 0)
                for (int c = 0; c < 4; ++c)
                    if (coin(t.key.child(c), salt + 200)) resident.insert(t.key.child(c));
        }
        const DrawnCut d = drawn_tiles(cut, resident_in(resident));
        expect_disjoint(d.tiles);
        for (const TileKey& t : d.tiles) EXPECT_TRUE(resident.count(t)) << "only resident tiles are drawn";
        // Every wanted tile is drawn, under a drawn ancestor, covered by drawn descendants, or a hole.
        const std::set<TileKey> drawn = as_set(d.tiles);
        size_t holes = 0;
        for (const LodTile& t : cut.tiles) {
            bool covered = drawn.count(t.key) > 0;
            for (int l = t.key.level + 1; l <= kMaxLevel && !covered; ++l) covered = drawn.count(t.key.ancestor(l)) > 0;
            for (const TileKey& k : d.tiles)
                if (!covered && k.level < t.key.level && k.ancestor(t.key.level) == t.key) covered = true;
            holes += !covered;
        }
        EXPECT_EQ(holes, d.holes);
    }
}

// The same stand-in, but the level-1 parents of the level-0 neighbours are resident: they
// replace those tiles, and every drawn neighbour is within one level again.
TEST(DrawnTiles, ResidentAncestorsRebalanceAStandInsNeighbours) {
    const TileKey p{2, 0, 0};
    const LodCut wanted = cut_of({p.child(0), p.child(1), p.child(2), p.child(3), {0, 4, 0}, {0, 4, 1}, {0, 4, 2}, {0, 4, 3}});
    const std::set<TileKey> resident{p, p.child(0), p.child(2), p.child(3), {0, 4, 0}, {0, 4, 1}, {0, 4, 2}, {0, 4, 3},
                                     {1, 2, 0}, {1, 2, 1}};
    const DrawnCut d = drawn_tiles(wanted, resident_in(resident));
    EXPECT_EQ(as_set(d.tiles), (std::set<TileKey>{p, {1, 2, 0}, {1, 2, 1}}));
    EXPECT_EQ(d.cracks, 0u);
    expect_disjoint(d.tiles);
}
