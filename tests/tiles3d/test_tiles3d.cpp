// The 3D Tiles layout (tiles3d/implicit_tileset.hpp) and the tile GLB (patchwork/tile_glb.hpp).
// The spec-level checks of a running server and of a static export, the glTF validator and the
// browser are in this folder's Node scripts and tests/browser (CTest runs them too).
#include "support/test_support.hpp"

#include "patchwork/build_tile.hpp"
#include "patchwork/error.hpp"
#include "tiles3d/implicit_tileset.hpp"
#include "lod/lod_world.hpp"
#include "patchwork/models.hpp"
#include "patchwork/tile_glb.hpp"

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>
#include <tiny_gltf.h>

#include <algorithm>
#include <bit>
#include <cmath>
#include <cstring>

using namespace patchwork;

namespace {

struct SubtreeFile {
    nlohmann::json json;
    std::vector<uint8_t> binary;
};

SubtreeFile parse_subtree(const std::vector<uint8_t>& bytes) {
    SubtreeFile f;
    EXPECT_GE(bytes.size(), 24u);
    EXPECT_EQ(std::memcmp(bytes.data(), "subt", 4), 0);
    uint32_t version = 0;
    uint64_t json_len = 0, bin_len = 0;
    std::memcpy(&version, bytes.data() + 4, 4);
    std::memcpy(&json_len, bytes.data() + 8, 8);
    std::memcpy(&bin_len, bytes.data() + 16, 8);
    EXPECT_EQ(version, 1u);
    EXPECT_EQ(json_len % 8, 0u);
    EXPECT_EQ(bin_len % 8, 0u);
    EXPECT_EQ(24 + json_len + bin_len, bytes.size());
    f.json = nlohmann::json::parse(bytes.begin() + 24, bytes.begin() + 24 + static_cast<std::ptrdiff_t>(json_len));
    f.binary.assign(bytes.begin() + 24 + static_cast<std::ptrdiff_t>(json_len), bytes.end());
    return f;
}

// Bit `i` of an availability object of `f` (constant or bitstream).
bool available(const SubtreeFile& f, const nlohmann::json& a, uint64_t i) {
    if (a.contains("constant")) return a["constant"].get<int>() == 1;
    const nlohmann::json& view = f.json["bufferViews"][a["bitstream"].get<size_t>()];
    const size_t at = view["byteOffset"].get<size_t>() + i / 8;
    EXPECT_LT(i / 8, view["byteLength"].get<size_t>());
    return (f.binary.at(at) >> (i % 8)) & 1u;
}

uint64_t morton(uint64_t x, uint64_t y) {
    uint64_t m = 0;
    for (int b = 0; b < 32; ++b) m |= ((x >> b) & 1u) << (2 * b) | ((y >> b) & 1u) << (2 * b + 1);
    return m;
}

// Level-0 tiles x -3..2, z -1..4, at levels 1..3.
TilesetCoverage small_region_coverage() {
    TilesetCoverage c;
    c.region = {-3, 2, -1, 4};
    c.level_min = 1;
    c.level_max = 3;
    return c;
}

} // namespace

TEST(Tiles3d, ImplicitTilesAndWorldTilesMapBothWaysAndNestAlike) {
    const Terrain terrain(test::small_world());
    for (int k : {1, 5, 9, 13}) {
        const ImplicitTileset ts(terrain, k);
        const TileRegion root = ts.root_region();
        EXPECT_EQ(root.x1 - root.x0 + 1, int64_t{1} << k);
        for (int d = 1; d <= k; ++d) {
            const uint64_t n = uint64_t{1} << d;
            for (const auto& [x, y] : {std::pair<uint64_t, uint64_t>{0, 0}, {n - 1, 0}, {0, n - 1}, {n - 1, n - 1}, {n / 2, n / 3}}) {
                const ImplicitTile t{d, x, y};
                const TileKey key = ts.world_key(t);
                EXPECT_EQ(key.level, k - d);
                EXPECT_EQ(ts.implicit_tile(key), t);
                for (int c = 0; c < 4 && d < k; ++c)
                    EXPECT_EQ(ts.world_key({d + 1, 2 * x + (c & 1), 2 * y + (c >> 1)}).parent(), key) << "child " << c;
                // The world tile lies inside the root.
                const TileCoord lo = key.first_level0();
                EXPECT_GE(lo.x, root.x0);
                EXPECT_LE(lo.x + key.span() - 1, root.x1);
                EXPECT_GE(lo.z, root.z0);
                EXPECT_LE(lo.z + key.span() - 1, root.z1);
            }
        }
    }
    EXPECT_THROW(ImplicitTileset(terrain, 0), patchwork::Error);
    EXPECT_THROW(ImplicitTileset(terrain, kMaxLevel + 2), patchwork::Error);
}

TEST(Tiles3d, EachBoxHoldsItsTileInTheTilesetFrame) {
    // glTF (X, Y, Z) is (X, -Z, Y) in the tileset frame: the box of a tile covers its world
    // square [x0, x1] x [z0, z1] as [x0, x1] x [-z1, -z0], and every height it can hold.
    const WorldParams p = test::small_world();
    const Terrain terrain(p);
    const ImplicitTileset ts(terrain, 6);
    const HeightRange h = terrain.height_range();
    for (const ImplicitTile t : {ImplicitTile{1, 0, 0}, ImplicitTile{1, 1, 0}, ImplicitTile{3, 5, 2}, ImplicitTile{6, 0, 63}, ImplicitTile{6, 40, 17}}) {
        const TileKey key = ts.world_key(t);
        const double edge = p.tile.size_m * static_cast<double>(key.span());
        const double x0 = static_cast<double>(key.x) * edge, z0 = static_cast<double>(key.z) * edge;
        const std::array<double, 12> b = ts.bounding_box(t);
        EXPECT_DOUBLE_EQ(b[0] - b[3], x0) << describe(ts, t);
        EXPECT_DOUBLE_EQ(b[0] + b[3], x0 + edge);
        EXPECT_DOUBLE_EQ(b[1] - b[7], -(z0 + edge));
        EXPECT_DOUBLE_EQ(b[1] + b[7], -z0);
        EXPECT_LE(b[2] - b[11], h.min_m);
        EXPECT_GE(b[2] + b[11], h.max_m);
    }
}

TEST(Tiles3d, GeometricErrorsHalveByDepthAndNeverClaimLessThanTheMeshBound) {
    for (double growth : {2.0, 1.5, 3.0}) {
        WorldParams p = test::small_world();
        p.lod.error_growth = growth;
        const Terrain terrain(p);
        const ImplicitTileset ts(terrain, 9);
        const LodWorld lw = lod_world(terrain);
        for (int d = 1; d <= 9; ++d) {
            EXPECT_DOUBLE_EQ(ts.geometric_error(d), ts.geometric_error(d - 1) / 2);
            const double bound = lw.geometric_error_m[static_cast<size_t>(9 - d)];
            EXPECT_GE(ts.geometric_error(d), bound * (1 - 1e-12)) << "growth " << growth << " depth " << d;
            if (growth == 2.0) {
                EXPECT_NEAR(ts.geometric_error(d), bound, 1e-9 * bound);
            }
        }
    }
}

TEST(Tiles3d, TheWholeWorldsSubtreesAreConstantsButTheRootsContent) {
    const Terrain terrain(test::small_world());
    const ImplicitTileset ts(terrain, 9);
    const SubtreeFile root = parse_subtree(ts.subtree_file({0, 0, 0}));
    EXPECT_EQ(root.json["tileAvailability"]["constant"], 1);
    EXPECT_EQ(root.json["childSubtreeAvailability"]["constant"], 1);
    const nlohmann::json& content = root.json["contentAvailability"][0];
    ASSERT_TRUE(content.contains("bitstream")) << root.json.dump();
    EXPECT_FALSE(available(root, content, 0)) << "the root is not a world tile";
    for (uint64_t i = 1; i < 341; ++i) EXPECT_TRUE(available(root, content, i));
    EXPECT_EQ(content["availableCount"], 340);
    // The last subtree row (depths 5..9) has no child subtrees.
    const SubtreeFile leaf = parse_subtree(ts.subtree_file({5, 7, 30}));
    EXPECT_EQ(leaf.json["tileAvailability"]["constant"], 1);
    EXPECT_EQ(leaf.json["contentAvailability"][0]["constant"], 1);
    EXPECT_EQ(leaf.json["childSubtreeAvailability"]["constant"], 0);
    EXPECT_THROW(ts.subtree_file({3, 0, 0}), patchwork::Error) << "subtrees start at multiples of 5";
}

TEST(Tiles3d, TheExtrasNameTheLevelsAndTheLevelZeroTilesCovered) {
    // A viewer that fetches tiles of its own (the web viewer's ground) asks for none outside.
    const Terrain terrain(test::small_world());
    const nlohmann::json part =
        nlohmann::json::parse(ImplicitTileset(terrain, 7, small_region_coverage()).tileset_json())["asset"]["extras"]["patchwork"];
    EXPECT_EQ(part["level_min"], 1);
    EXPECT_EQ(part["level_max"], 3);
    EXPECT_EQ(part["region"], (nlohmann::json{{"x0", -3}, {"x1", 2}, {"z0", -1}, {"z1", 4}}));
    const nlohmann::json whole = nlohmann::json::parse(ImplicitTileset(terrain, 7).tileset_json())["asset"]["extras"]["patchwork"];
    EXPECT_EQ(whole["region"], (nlohmann::json{{"x0", -64}, {"x1", 63}, {"z0", -64}, {"z1", 63}})) << "the whole root of level 7";
    EXPECT_EQ(whole["level_max"], 6);
}

TEST(Tiles3d, ARegionsSubtreesSayExactlyWhichTilesItHolds) {
    const Terrain terrain(test::small_world());
    const ImplicitTileset ts(terrain, 7, small_region_coverage());
    const std::vector<ImplicitTile> content = ts.content_tiles();
    // Level 3 (8x8 tiles): x -1..0, z -1..0; level 2: x -1..0, z -1..1; level 1: x -2..1, z -1..2.
    EXPECT_EQ(content.size(), 4u + 6u + 16u);
    size_t seen = 0;
    for (const ImplicitTile& r : ts.subtree_roots()) {
        const SubtreeFile f = parse_subtree(ts.subtree_file(r));
        const int levels = std::min(ImplicitTileset::kSubtreeLevels, ts.available_levels() - r.depth);
        for (int l = 0; l < levels; ++l)
            for (uint64_t y = 0; y < (uint64_t{1} << l); ++y)
                for (uint64_t x = 0; x < (uint64_t{1} << l); ++x) {
                    const uint64_t i = (((uint64_t{1} << (2 * l)) - 1) / 3) + morton(x, y);
                    const ImplicitTile t{r.depth + l, (r.x << l) + x, (r.y << l) + y};
                    const bool has = available(f, f.json["contentAvailability"][0], i);
                    const bool want = std::find(content.begin(), content.end(), t) != content.end();
                    EXPECT_EQ(has, want) << describe(ts, t);
                    seen += has;
                    if (has) {
                        EXPECT_TRUE(available(f, f.json["tileAvailability"], i)) << "content implies the tile";
                        EXPECT_GE(ts.world_key(t).level, 1);
                        EXPECT_LE(ts.world_key(t).level, 3);
                    }
                }
    }
    EXPECT_EQ(seen, content.size());
    // Tile metadata: one TILE_BOUNDING_BOX row per available tile, in tileAvailability order.
    for (const ImplicitTile& r : ts.subtree_roots()) {
        const SubtreeFile f = parse_subtree(ts.subtree_file(r));
        ASSERT_EQ(f.json["tileMetadata"], 0);
        const nlohmann::json& table = f.json["propertyTables"][0];
        EXPECT_EQ(table["class"], "tile");
        const nlohmann::json& view = f.json["bufferViews"][table["properties"]["boundingBox"]["values"].get<size_t>()];
        EXPECT_EQ(view["byteOffset"].get<size_t>() % 8, 0u);
        std::vector<ImplicitTile> available;
        for (int l = 0; l < ImplicitTileset::kSubtreeLevels; ++l)
            for (uint64_t m = 0; m < (uint64_t{1} << (2 * l)); ++m) {
                uint64_t x = 0, y = 0;
                for (int b = 0; b < l; ++b) x |= ((m >> (2 * b)) & 1u) << b, y |= ((m >> (2 * b + 1)) & 1u) << b;
                const ImplicitTile t{r.depth + l, (r.x << l) + x, (r.y << l) + y};
                if (ts.tile_available(t)) available.push_back(t);
            }
        ASSERT_EQ(table["count"].get<size_t>(), available.size());
        ASSERT_EQ(view["byteLength"].get<size_t>(), available.size() * 12 * sizeof(double));
        for (size_t k = 0; k < available.size(); ++k) {
            double row[12];
            std::memcpy(row, f.binary.data() + view["byteOffset"].get<size_t>() + k * sizeof row, sizeof row);
            const std::array<double, 12> want = ts.tile_volume(available[k]);
            for (int i = 0; i < 12; ++i) EXPECT_EQ(row[i], want[static_cast<size_t>(i)]) << describe(ts, available[k]);
        }
    }
    TilesetCoverage c = small_region_coverage();
    c.region = {-70, 0, 0, 0};
    EXPECT_THROW(ImplicitTileset(terrain, 7, c), patchwork::Error) << "the region leaves the root";
    c.region = {0, 0, 0, 0};
    c.level_max = 7;
    EXPECT_THROW(ImplicitTileset(terrain, 7, c), patchwork::Error) << "level 7 is not under root level 7";
}

TEST(Tiles3d, ATilesGlbSitsAtItsCornerAndHoldsTheTilesParts) {
    const WorldParams p = test::small_world();
    const Terrain terrain(p);
    BuildContext ctx;
    // A level-0 tile with trees or sheep (the first one along a row), and a level-2 tile.
    const auto has_objects = [](const Tile& t) {
        for (const Instance& i : t.objects.items)
            if (i.kind != ModelKind::Cloud) return true;
        return false;
    };
    TileKey with_objects{0, 0, 0};
    while (!has_objects(build_tile(terrain, with_objects, ctx)) && with_objects.x < 64) ++with_objects.x;
    for (const TileKey key : {with_objects, TileKey{2, -1, 1}}) {
        const Tile tile = build_tile(terrain, key, ctx);
        TileGlbSummary s;
        const std::vector<uint8_t> glb = tile_glb(tile, {}, &s);
        tinygltf::Model m;
        tinygltf::TinyGLTF loader;
        std::string err, warn;
        ASSERT_TRUE(loader.LoadBinaryFromMemory(&m, &err, &warn, glb.data(), static_cast<unsigned>(glb.size()))) << err;
        ASSERT_FALSE(m.nodes.empty());
        size_t instances = 0;
        for (const tinygltf::Node& n : m.nodes) {
            ASSERT_EQ(n.translation.size(), 3u) << n.name;
            EXPECT_EQ(n.translation[0], static_cast<double>(key.x) * tile.size_m);
            EXPECT_EQ(n.translation[2], static_cast<double>(key.z) * tile.size_m);
            const tinygltf::Accessor& pos = m.accessors[static_cast<size_t>(m.meshes[static_cast<size_t>(n.mesh)].primitives[0].attributes.at("POSITION"))];
            if (n.name == "terrain" || n.name == "water") {
                EXPECT_GE(pos.minValues[0], -1e-3);
                EXPECT_LE(pos.maxValues[0], tile.size_m + 1e-3);
                EXPECT_GE(pos.minValues[2], -1e-3);
                EXPECT_LE(pos.maxValues[2], tile.size_m + 1e-3);
            }
            if (n.extensions.count("EXT_mesh_gpu_instancing"))
                instances += m.accessors[static_cast<size_t>(n.extensions.at("EXT_mesh_gpu_instancing").Get("attributes").Get("TRANSLATION").GetNumberAsInt())].count;
        }
        EXPECT_EQ(m.nodes[0].name, "terrain");
        EXPECT_EQ(instances, s.instances);
        size_t objects = 0;
        for (const Instance& i : tile.objects.items) objects += i.kind != ModelKind::Cloud;
        EXPECT_EQ(instances, objects) << "every tree and sheep, no cloud";
        if (key.level == 0) {
            EXPECT_GT(instances, 0u);
        }
    }
}

TEST(Tiles3d, EveryTreeAndSheepFitsItsTilesVolumeButNotAlwaysTheImplicitBox) {
    // Each instance's model, scaled, reaches at most its horizontal radius from its position;
    // the volume (tile_volume) must hold that for every instance of every level-0 tile here.
    const WorldParams p = test::small_world();
    const Terrain terrain(p);
    const ImplicitTileset ts(terrain, 6);
    BuildContext ctx;
    double worst_overhang = 0.0;
    for (int64_t x = -3; x <= 3; ++x)
        for (int64_t z = -3; z <= 3; ++z) {
            const Tile tile = build_tile(terrain, TileKey{0, x, z}, ctx);
            const std::array<double, 12> v = ts.tile_volume(ts.implicit_tile(tile.key));
            const double x0 = static_cast<double>(x) * tile.size_m, z0 = static_cast<double>(z) * tile.size_m;
            for (const Instance& i : tile.objects.items) {
                if (i.kind == ModelKind::Cloud) continue;
                double radius = 0.0;
                for (const glm::vec3& q : make_model(i.kind).positions) radius = std::max(radius, std::hypot(double(q.x), double(q.z)));
                radius *= i.scale;
                const double wx = x0 + i.position.x, wz = z0 + i.position.z;  // world; tileset frame (wx, -wz)
                EXPECT_LE(v[0] - v[3], wx - radius) << describe(tile.key);
                EXPECT_GE(v[0] + v[3], wx + radius) << describe(tile.key);
                EXPECT_LE(v[1] - v[7], -wz - radius) << describe(tile.key);
                EXPECT_GE(v[1] + v[7], -wz + radius) << describe(tile.key);
                worst_overhang = std::max({worst_overhang, radius - i.position.x, i.position.x + radius - tile.size_m,
                                           radius - i.position.z, i.position.z + radius - tile.size_m});
            }
        }
    // The reason for the wider volumes: some canopy does lean over its tile's square.
    EXPECT_GT(worst_overhang, 0.0);
}
