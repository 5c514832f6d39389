// Levels of detail (DESIGN.md §8): level-L tiles keep the determinism, seam and error contracts
// of level 0, their borders nest, and a mixed-level selection stitched for drawing is one
// watertight surface.
#include "patchwork/border.hpp"
#include "patchwork/cloud_sky.hpp"
#include "patchwork/error.hpp"
#include "patchwork/field_map.hpp"
#include "patchwork/lod_stitch.hpp"
#include "patchwork/region.hpp"
#include "patchwork/tile_codec.hpp"

#include "test_support.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <bit>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <map>
#include <set>
#include <tuple>

using namespace patchwork;

namespace {

// Vertex positions in a frame whose origin is level-0 tile `ref`: integer tile offsets first,
// so the doubles stay exact far from the origin.
using Point = std::pair<double, double>;

struct Surface {
    std::map<Point, uint32_t> height_bits;
    std::map<std::pair<Point, Point>, int> directed;
    int height_conflicts = 0;
};

void add_mesh(Surface& s, const WorldParams& p, TileKey key, const TileMesh& m, TileCoord ref) {
    const double S = p.tile.size_m;
    const double ox = static_cast<double>(key.x * key.span() - ref.x) * S, oz = static_cast<double>(key.z * key.span() - ref.z) * S;
    std::vector<Point> pts;
    for (const auto& v : m.positions) {
        pts.emplace_back(ox + v.x, oz + v.z);
        auto [it, fresh] = s.height_bits.try_emplace(pts.back(), std::bit_cast<uint32_t>(v.y));
        if (!fresh && it->second != std::bit_cast<uint32_t>(v.y)) ++s.height_conflicts;
    }
    for (size_t k = 0; k < m.indices.size(); k += 3)
        for (int e = 0; e < 3; ++e) ++s.directed[{pts[m.indices[k + e]], pts[m.indices[k + (e + 1) % 3]]}];
}

// Counts the edges that break watertightness of a surface whose outline is the square
// [0, extent]² of the frame: open edges inside it (cracks, T-junctions), edges used twice in
// one direction (overlaps), and shared vertices with different heights.
struct Defects {
    int open_inside = 0, doubled = 0, height_conflicts = 0;
};
Defects defects(const Surface& s, double extent) {
    Defects d;
    d.height_conflicts = s.height_conflicts;
    const auto on_outline = [&](const Point& a, const Point& b) {
        return (a.first == 0.0 && b.first == 0.0) || (a.first == extent && b.first == extent) ||
               (a.second == 0.0 && b.second == 0.0) || (a.second == extent && b.second == extent);
    };
    for (const auto& [edge, count] : s.directed) {
        if (count > 1) ++d.doubled;
        if (!s.directed.count({edge.second, edge.first}) && !on_outline(edge.first, edge.second)) ++d.open_inside;
    }
    return d;
}

// A balanced mixed-level selection of a square: one level-2 tile at `base`, a ring of level-1
// tiles around it, a ring of level-0 tiles around those. Returns the keys and the level-0 tile
// at the outline's lower corner; the outline is 12 level-0 tiles across.
std::vector<TileKey> rings(TileCoord base2, TileCoord& corner) {
    std::vector<TileKey> keys{{2, base2.x, base2.z}};
    const int64_t x1 = 2 * base2.x, z1 = 2 * base2.z;  // the level-2 tile's first level-1 tile
    for (int64_t z = z1 - 1; z <= z1 + 2; ++z)
        for (int64_t x = x1 - 1; x <= x1 + 2; ++x)
            if (!(x >= x1 && x <= x1 + 1 && z >= z1 && z <= z1 + 1)) keys.push_back({1, x, z});
    const int64_t x0 = 2 * (x1 - 1), z0 = 2 * (z1 - 1);  // the level-1 ring's first level-0 tile
    for (int64_t z = z0 - 2; z <= z0 + 9; ++z)
        for (int64_t x = x0 - 2; x <= x0 + 9; ++x)
            if (!(x >= x0 && x <= x0 + 7 && z >= z0 && z <= z0 + 7)) keys.push_back({0, x, z});
    corner = {x0 - 2, z0 - 2};
    return keys;
}

void expect_stitched_selection_watertight(const WorldParams& p, TileCoord base2) {
    TileCoord corner;
    const std::vector<TileKey> keys = rings(base2, corner);
    const std::vector<Tile> tiles = build_tiles(p, keys, 0);
    std::vector<const Tile*> ptrs;
    for (const Tile& t : tiles) ptrs.push_back(&t);
    StitchReport report;
    const std::vector<TileMesh> drawn = stitch_terrain(p, ptrs, &report);
    Surface s;
    for (size_t k = 0; k < tiles.size(); ++k) add_mesh(s, p, tiles[k].key, drawn[k], corner);
    const Defects d = defects(s, 12.0 * p.tile.size_m);
    EXPECT_EQ(d.open_inside, 0) << "open edges inside the selection: a crack or a T-junction";
    EXPECT_EQ(d.doubled, 0) << "an edge used twice in one direction: overlapping triangles";
    EXPECT_EQ(d.height_conflicts, 0) << "a shared vertex with two heights";
    EXPECT_EQ(report.unbalanced, 0u);
    EXPECT_GT(report.vertices_lowered, 0u);
    EXPECT_GT(report.vertices_inserted, 0u);

    // The same tiles unstitched do crack: the test above can fail.
    Surface raw;
    for (const Tile& t : tiles) add_mesh(raw, p, t.key, t.terrain, corner);
    EXPECT_GT(defects(raw, 12.0 * p.tile.size_m).open_inside, 0);
}

} // namespace

TEST(Lod, StitchedMixedLevelSelectionIsWatertightNearTheOrigin) {
    expect_stitched_selection_watertight(test::small_world(3), {0, 0});
    expect_stitched_selection_watertight(test::small_world(8), {-1, 2});
}

TEST(Lod, StitchedMixedLevelSelectionIsWatertightNearTile2To31) {
    const int64_t far = int64_t{1} << 29;  // level-2 x = 2^29: level-0 tile 2^31
    expect_stitched_selection_watertight(test::small_world(3), {far, -far});
}

TEST(Lod, StitchedSelectionOfTheDefaultWorldIsWatertight) {
    expect_stitched_selection_watertight(WorldParams{}, {0, 0});
}

TEST(Lod, StitchedSelectionIsWatertightWithThePaperSampler) {
    WorldParams p = test::small_world(9);
    p.sampling.mode = "paper";
    expect_stitched_selection_watertight(p, {0, 0});
    expect_stitched_selection_watertight(p, {3, -2});
}

TEST(Lod, SameLevelNeighboursAreWatertightAtEveryLevel) {
    const WorldParams p = test::small_world(5);
    for (int level : {1, 3, 6, 10, 12}) {
        for (int64_t base : {int64_t{0}, (int64_t{1} << (31 - std::min(level, 31))) - 1}) {
            std::vector<TileKey> keys;
            for (int64_t z = 0; z < 3; ++z)
                for (int64_t x = 0; x < 3; ++x) keys.push_back({level, base + x, base + z});
            const std::vector<Tile> tiles = build_tiles(p, keys, 0);
            Surface s;
            const TileCoord ref{base << level, base << level};
            for (const Tile& t : tiles) add_mesh(s, p, t.key, t.terrain, ref);
            const Defects d = defects(s, 3.0 * p.tile.size_m * static_cast<double>(int64_t{1} << level));
            EXPECT_EQ(d.open_inside, 0) << "level " << level << " base " << base;
            EXPECT_EQ(d.doubled, 0) << "level " << level;
            EXPECT_EQ(d.height_conflicts, 0) << "level " << level;
        }
    }
}

TEST(Lod, CoarseBorderVerticesAreASubsetOfTheFineOnes) {
    const WorldParams p = WorldParams{};
    for (int level : {0, 1, 4}) {
        const TileKey fine{level, 2, -2};  // its bottom and left sides lie on the parent's lines
        const TileKey coarse = fine.parent();
        const std::vector<Tile> t = build_tiles(p, std::vector<TileKey>{fine, coarse}, 1);
        const double Sf = t[0].size_m;
        // The fine tile's bottom side (z = 0) lies on the coarse tile's bottom side, at x offset
        // (fine.x - 2 coarse.x) Sf.
        const double off = static_cast<double>(fine.x - 2 * coarse.x) * Sf;
        std::set<double> fine_x, coarse_x;
        for (uint32_t b = 0; b < t[0].terrain.border_vertex_count; ++b)
            if (t[0].terrain.positions[b].z == 0.0f) fine_x.insert(off + t[0].terrain.positions[b].x);
        for (uint32_t b = 0; b < t[1].terrain.border_vertex_count; ++b) {
            const glm::vec3& v = t[1].terrain.positions[b];
            if (v.z == 0.0f && v.x >= off && v.x <= off + Sf) {
                EXPECT_TRUE(fine_x.count(v.x)) << "level " << level << ": coarse vertex at x = " << v.x << " missing on the fine side";
            }
            if (v.z == 0.0f && v.x >= off && v.x <= off + Sf) coarse_x.insert(v.x);
        }
        EXPECT_GE(coarse_x.size(), 2u);
    }
}

TEST(Lod, TheCoarserEdgeCacheMatchesWholeNamesAndForgetsTheLeastRecentlyUsed) {
    CoarserEdgeCache cache;
    const auto edge = [](int k) { return EdgeVertices{{0, k, 256}, {1.0f, static_cast<float>(k), 2.0f}}; };
    const size_t n = CoarserEdgeCache::kCapacity;
    for (size_t k = 0; k < n; ++k) cache.store(1, 2, static_cast<int64_t>(k) * 1024, -2048, true, edge(static_cast<int>(k)));
    for (size_t k = 0; k < n; ++k) {
        const EdgeVertices* e = cache.find(1, 2, static_cast<int64_t>(k) * 1024, -2048, true);
        ASSERT_NE(e, nullptr) << k;
        EXPECT_EQ(e->positions, edge(static_cast<int>(k)).positions);
        EXPECT_EQ(e->heights, edge(static_cast<int>(k)).heights);
    }
    // Every part of the name counts: terrain, level, start, line, direction.
    EXPECT_EQ(cache.find(2, 2, 0, -2048, true), nullptr);
    EXPECT_EQ(cache.find(1, 3, 0, -2048, true), nullptr);
    EXPECT_EQ(cache.find(1, 2, 1, -2048, true), nullptr);
    EXPECT_EQ(cache.find(1, 2, 0, 2048, true), nullptr);
    EXPECT_EQ(cache.find(1, 2, 0, -2048, false), nullptr);
    // Full: touching the first entry makes the second the least recently used, which goes.
    ASSERT_NE(cache.find(1, 2, 0, -2048, true), nullptr);
    cache.store(1, 2, 0, -2048, false, edge(7));
    EXPECT_NE(cache.find(1, 2, 0, -2048, true), nullptr);
    EXPECT_EQ(cache.find(1, 2, 1024, -2048, true), nullptr);
    ASSERT_NE(cache.find(1, 2, 0, -2048, false), nullptr);
    EXPECT_EQ(cache.find(1, 2, 0, -2048, false)->positions, edge(7).positions);
    cache.clear();
    EXPECT_EQ(cache.find(1, 2, 0, -2048, true), nullptr);
    EXPECT_EQ(cache.find(1, 2, 0, -2048, false), nullptr);
}

TEST(Lod, ErrorBoundHoldsAtEveryLevel) {
    const WorldParams p;
    const Terrain terrain(p);
    for (int level = 0; level <= kMaxLevel; level += 2) {
        BuildContext ctx;
        const Tile t = build_tile(terrain, TileKey{level, 1, -1}, ctx, TileBuildOptions{.measure_error = true});
        const double bound = terrain.mesh_max_error_m(level);
        EXPECT_DOUBLE_EQ(t.stats.max_error_bound_m, bound);
        if (!t.stats.budget_reached) {
            EXPECT_LE(t.stats.max_error_m, bound * (1 + 1e-9)) << "level " << level;
        }
        EXPECT_DOUBLE_EQ(t.size_m, p.tile.size_m * static_cast<double>(int64_t{1} << level));
    }
    // The bound grows by lod.error_growth per level.
    EXPECT_DOUBLE_EQ(terrain.mesh_max_error_m(3), terrain.mesh_max_error_m(0) * 8.0);
}

TEST(Lod, LevelTilesAreBitIdenticalOnAnyThreadCountAndRoundTrip) {
    const WorldParams p;
    std::vector<TileKey> keys;
    for (int level : {1, 2, 5, 9}) keys.push_back({level, 1, -2}), keys.push_back({level, -(int64_t{1} << (31 - level)), 3});
    const std::vector<Tile> one = build_tiles(p, keys, 1), two = build_tiles(p, keys, 2);
    for (size_t k = 0; k < keys.size(); ++k) {
        EXPECT_EQ(one[k].content_hash(), two[k].content_hash()) << describe(keys[k]);
        EXPECT_EQ(decode_tile(encode_tile(one[k])).canonical_encoding(), one[k].canonical_encoding());
        EXPECT_EQ(one[k].key, keys[k]);
        EXPECT_EQ(one[k].objects.items.size(), 0u) << "objects are left out above level 0";
    }
}

TEST(Lod, BadLevelsAreRefused) {
    BuildContext ctx;
    EXPECT_THROW(build_tile(WorldParams{}, TileKey{-1, 0, 0}, ctx), Error);
    EXPECT_THROW(build_tile(WorldParams{}, TileKey{kMaxLevel + 1, 0, 0}, ctx), Error);
    std::string out;
    EXPECT_EQ(test::run_patchwork("tile --x 0 --z 0 --level 13", out), 2);
    EXPECT_NE(out.find("--level"), std::string::npos) << out;
    EXPECT_EQ(test::run_patchwork("tile --x 0 --z 0 --level -1", out), 2);
    EXPECT_EQ(test::run_patchwork("tile --x 0 --z 0 --level 3 --json", out), 0);
    EXPECT_NE(out.find("\"level\": 3"), std::string::npos) << out;
}

TEST(Lod, ExportViewWritesTheStitchedCutAndRefusesBadViews) {
    test::TempDir dir;
    const std::string out = (dir.path() / "view").string();
    std::string log;
    ASSERT_EQ(test::run_patchwork("export --view 0,300,0 --look-at 0,250,-5000 --per-tile --out '" + out + "'", log), 0) << log;
    std::ifstream in(out + "/selection.json");
    std::stringstream ss;
    ss << in.rdbuf();
    const std::string json = ss.str();
    for (const char* key : {"\"camera\"", "\"pixel_error\"", "\"view_distance_m\"", "\"tiles\"", "\"level\": 6", "\"level\": 0"})
        EXPECT_NE(json.find(key), std::string::npos) << key << " missing in selection.json";
    EXPECT_TRUE(std::filesystem::exists(out + "/tile_L0_0_-1.obj")) << log;

    const std::string base = "export --per-tile --out '" + (dir.path() / "bad").string() + "' ";
    EXPECT_EQ(test::run_patchwork(base + "--view 0,-300,0 --look-at 0,0,-100", log), 2);
    EXPECT_NE(log.find("below the ground"), std::string::npos) << log;
    EXPECT_EQ(test::run_patchwork(base + "--view 0,300,0 --look-at 0,0,-100 --size 0x0", log), 2);
    EXPECT_NE(log.find("--size"), std::string::npos) << log;
    EXPECT_EQ(test::run_patchwork(base + "--view 0,300,0 --look-at 0,300,0", log), 2);
    EXPECT_NE(log.find("--look-at"), std::string::npos) << log;
    EXPECT_EQ(test::run_patchwork(base + "--view 0,300,0 --look-at 0,0,-100 --pixel-error 0", log), 2);
    EXPECT_NE(log.find("--pixel-error"), std::string::npos) << log;
    EXPECT_FALSE(std::filesystem::exists(dir.path() / "bad"));
}

TEST(Lod, BakeWithLevelsStoresEveryLevelAndCacheInfoCountsThem) {
    test::TempDir dir;
    const std::string db = (dir.path() / "w.db").string();
    std::string log;
    const std::string world = " --set tile.size_m=64 --set tile.samples=33";
    ASSERT_EQ(test::run_patchwork("bake --region 0:3,0:3 --levels 0:2 --cache '" + db + "' --quiet" + world, log), 0) << log;
    // 16 level-0 tiles, 4 level-1, 1 level-2.
    EXPECT_NE(log.find("baked 21 tiles"), std::string::npos) << log;
    ASSERT_EQ(test::run_patchwork("cache info '" + db + "'", log), 0) << log;
    EXPECT_NE(log.find("level 0        16 tiles"), std::string::npos) << log;
    EXPECT_NE(log.find("level 2        1 tiles"), std::string::npos) << log;
    ASSERT_EQ(test::run_patchwork("cache verify '" + db + "' --regenerate", log), 0) << log;
    EXPECT_NE(log.find("21 tiles good, 0 bad"), std::string::npos) << log;
    EXPECT_EQ(test::run_patchwork("bake --region 0:1,0:1 --levels 3:1 --cache '" + db + "'" + world, log), 2);
    EXPECT_NE(log.find("--levels"), std::string::npos) << log;
}

// The level-0 bug this replaced: triangles inside a farmland field that were steeper or higher
// than the farmland rule kept the grass colour, so yellow fields showed green wedges.
TEST(Lod, AFarmlandFieldIsOneColourOutToItsBoundaryAtEveryCrispLevel) {
    WorldParams p;
    p.seed = 4;
    const Terrain terrain(p);
    const FieldMap map(terrain);
    size_t checked = 0;
    for (const TileKey key : {TileKey{0, 1, 1}, TileKey{0, 2, 2}, TileKey{0, 3, 1}, TileKey{1, 0, 0}, TileKey{2, 0, 0}}) {
        BuildContext ctx;
        const Tile t = build_tile(terrain, key, ctx);
        const double spacing = t.size_m / static_cast<double>(p.tile.samples - 1), step = static_cast<double>(key.span());
        const int64_t ix0 = key.x * key.span() * (p.tile.samples - 1), iz0 = key.z * key.span() * (p.tile.samples - 1);
        for (size_t k = 0; k < t.terrain.triangle_count(); ++k) {
            const glm::vec3& a = t.terrain.positions[t.terrain.indices[3 * k]];
            const glm::vec3& b = t.terrain.positions[t.terrain.indices[3 * k + 1]];
            const glm::vec3& c = t.terrain.positions[t.terrain.indices[3 * k + 2]];
            if ((static_cast<double>(a.y) + b.y + c.y) / 3.0 < p.water.level_m || t.terrain.face_normals[k].y <= 0.0f) continue;
            const double xs = (static_cast<double>(a.x) + b.x + c.x) / 3.0 / spacing * step;
            const double zs = (static_cast<double>(a.z) + b.z + c.z) / 3.0 / spacing * step;
            const FieldId f = map.field_at({ix0 + static_cast<int64_t>(std::floor(xs)), iz0 + static_cast<int64_t>(std::floor(zs)),
                                            xs - std::floor(xs), zs - std::floor(zs)});
            if (!map.is_farmland(f)) continue;
            ++checked;
            EXPECT_EQ(t.terrain.face_colors[k], map.crop_color(f)) << describe(key) << " triangle " << k;
        }
    }
    EXPECT_GT(checked, 500u);
}

// The water's depth tint is per vertex, from the depth at that corner sample: water seen from
// the air shades smoothly instead of showing its cells as a grid.
TEST(Lod, WaterTintIsTheSameAtEveryCornerSharedByQuadsAndTiles) {
    const WorldParams p;
    std::vector<TileKey> keys;
    for (int64_t z = 0; z < 3; ++z)
        for (int64_t x = 0; x < 3; ++x) keys.push_back({0, 3 + x, 1 + z});  // a coast near the origin
    const std::vector<Tile> tiles = build_tiles(p, keys, 0);
    std::map<std::pair<double, double>, glm::u8vec3> tint;
    size_t shared = 0, quads = 0;
    for (const Tile& t : tiles) {
        ASSERT_EQ(t.water.vertex_colors.size(), t.water.positions.size());
        quads += t.water.positions.size() / 4;
        for (size_t k = 0; k < t.water.positions.size(); ++k) {
            const glm::vec3& v = t.water.positions[k];
            const std::pair<double, double> at{static_cast<double>(t.key.x) * t.size_m + v.x, static_cast<double>(t.key.z) * t.size_m + v.z};
            auto [it, fresh] = tint.try_emplace(at, t.water.vertex_colors[k]);
            if (!fresh) {
                ++shared;
                EXPECT_EQ(it->second, t.water.vertex_colors[k]) << "at " << at.first << ", " << at.second;
            }
        }
    }
    EXPECT_GT(quads, 50u) << "the region should hold water";
    EXPECT_GT(shared, quads);
}

// The viewer draws clouds to the horizon from the rule alone; they must be the very clouds the
// level-0 tiles carry (same place, size and shape), so nothing jumps when tiles change level.
TEST(Lod, TheSkysCloudsAreTheLevel0TilesClouds) {
    WorldParams p = test::small_world(6);
    p.objects.clouds_per_tile = 2.0;
    std::vector<TileCoord> coords;
    for (int64_t z = -3; z <= 3; ++z)
        for (int64_t x = -3; x <= 3; ++x) coords.push_back({x, z});
    const std::vector<Tile> tiles = build_tiles(p, coords, 0);
    const glm::dvec3 camera(0.5 * p.tile.size_m, p.water.level_m + p.objects.cloud_height_m, 0.5 * p.tile.size_m);
    const double distance = 2.5 * p.tile.size_m;  // well inside the 7×7 block
    struct Cloud {
        glm::dvec3 at;
        uint32_t shape;
    };
    std::vector<Cloud> from_tiles, from_sky;
    for (const Tile& t : tiles)
        for (const Instance& i : t.objects.items) {
            if (i.kind != ModelKind::Cloud) continue;
            EXPECT_LT(i.variant, kCloudShapes);
            const glm::dvec3 d(static_cast<double>(t.key.x) * t.size_m + i.position.x - camera.x, i.position.y - camera.y,
                               static_cast<double>(t.key.z) * t.size_m + i.position.z - camera.z);
            if (glm::length(d) <= distance) from_tiles.push_back({d, i.variant});
        }
    CloudSky sky(p, distance, 0.5 * distance);
    sky.update(camera, {1.0, 0.0, 0.0}, -1.0);  // the whole sphere
    for (uint32_t shape = 0; shape < kCloudShapes; ++shape)
        for (const auto* list : {&sky.near()[shape], &sky.far()[shape]})
            for (size_t k = 0; k < list->size(); k += 8) from_sky.push_back({{(*list)[k], (*list)[k + 1], (*list)[k + 2]}, shape});
    EXPECT_GT(from_tiles.size(), 10u);
    ASSERT_EQ(from_sky.size(), from_tiles.size());
    // Each tile cloud has a sky cloud of the same shape at the same place (to float rounding:
    // the sky's positions are relative to the camera).
    for (const Cloud& c : from_tiles) {
        const bool found = std::any_of(from_sky.begin(), from_sky.end(), [&](const Cloud& s) {
            return s.shape == c.shape && glm::length(s.at - c.at) < 0.005;
        });
        EXPECT_TRUE(found) << "a tile's cloud at " << c.at.x << ", " << c.at.y << ", " << c.at.z << " is not in the sky";
    }
}
