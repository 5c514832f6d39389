// Compact tile content (tile_glb.hpp's TileCompression::Meshopt): decoded with meshoptimizer's
// own decoder it is the uncompressed tile's triangles and colours, its positions within half a
// quantization step and its neighbours' shared border vertices at the same places bit for bit;
// and the URLs, the georeference and the tileset that name and place it.
#include "support/test_support.hpp"

#include "patchwork/build_tile.hpp"
#include "patchwork/tile_glb.hpp"
#include "tiles3d/georeference.hpp"
#include "tiles3d/implicit_tileset.hpp"

#include <gtest/gtest.h>
#include <meshoptimizer.h>
#include <nlohmann/json.hpp>

#include <glm/vec3.hpp>

#include <array>
#include <cmath>
#include <cstring>
#include <map>
#include <set>
#include <tuple>

using namespace patchwork;

namespace {

using json = nlohmann::json;

// A GLB read back as a client reads it: every buffer view decoded (meshopt's codecs and
// filters where the view says so).
struct DecodedGlb {
    json j;
    std::vector<std::vector<uint8_t>> views;

    explicit DecodedGlb(const std::vector<uint8_t>& glb) {
        uint32_t json_len = 0;
        std::memcpy(&json_len, glb.data() + 12, 4);
        j = json::parse(glb.begin() + 20, glb.begin() + 20 + json_len);
        const size_t bin = 20 + json_len + 8;
        for (const json& v : j["bufferViews"]) {
            std::vector<uint8_t> out(v["byteLength"].get<size_t>());
            if (v.contains("extensions") && v["extensions"].contains("EXT_meshopt_compression")) {
                const json& e = v["extensions"]["EXT_meshopt_compression"];
                const uint8_t* src = glb.data() + bin + e.value("byteOffset", 0);
                const size_t len = e["byteLength"], count = e["count"], stride = e["byteStride"];
                EXPECT_EQ(out.size(), count * stride);
                if (e["mode"] == "TRIANGLES") {
                    EXPECT_EQ(meshopt_decodeIndexBuffer(out.data(), count, stride, src, len), 0);
                } else {
                    EXPECT_EQ(e["mode"], "ATTRIBUTES");
                    EXPECT_EQ(meshopt_decodeVertexBuffer(out.data(), count, stride, src, len), 0);
                }
                const std::string filter = e.value("filter", "NONE");
                if (filter == "EXPONENTIAL") meshopt_decodeFilterExp(out.data(), count, stride);
                if (filter == "QUATERNION") meshopt_decodeFilterQuat(out.data(), count, stride);
            } else {
                std::memcpy(out.data(), glb.data() + bin + v.value("byteOffset", 0), out.size());
            }
            views.push_back(std::move(out));
        }
    }

    // Element `i` of accessor `a` as doubles (normalized components mapped to [0, 1] or [-1, 1]).
    std::vector<double> element(size_t a, size_t i) const {
        const json& acc = j["accessors"][a];
        const json& view = j["bufferViews"][acc["bufferView"].get<size_t>()];
        const int type = acc["componentType"];
        const size_t n = acc["type"] == "SCALAR" ? 1 : acc["type"] == "VEC3" ? 3 : 4;
        const size_t size = type == 5126 || type == 5125 ? 4 : type == 5122 || type == 5123 ? 2 : 1;
        const size_t stride = view.value("byteStride", n * size);
        const uint8_t* p = views[acc["bufferView"].get<size_t>()].data() + acc.value("byteOffset", 0) + i * stride;
        const bool normalized = acc.value("normalized", false);
        std::vector<double> out(n);
        for (size_t c = 0; c < n; ++c) {
            const uint8_t* q = p + c * size;
            double v = 0;
            if (type == 5126) { float f; std::memcpy(&f, q, 4); v = f; }
            else if (type == 5125) { uint32_t u; std::memcpy(&u, q, 4); v = u; }
            else if (type == 5123) { uint16_t u; std::memcpy(&u, q, 2); v = normalized ? u / 65535.0 : u; }
            else if (type == 5122) { int16_t s; std::memcpy(&s, q, 2); v = normalized ? std::max(s / 32767.0, -1.0) : s; }
            else if (type == 5121) { v = normalized ? q[0] / 255.0 : q[0]; }
            out[c] = v;
        }
        return out;
    }
    size_t count(size_t a) const { return j["accessors"][a]["count"]; }

    const json& node(const std::string& name) const {
        for (const json& n : j["nodes"])
            if (n["name"] == name) return n;
        ADD_FAILURE() << "no node " << name;
        return j["nodes"][0];
    }
    bool has_node(const std::string& name) const {
        for (const json& n : j["nodes"])
            if (n["name"] == name) return true;
        return false;
    }
    const json& primitive(const json& n) const { return j["meshes"][n["mesh"].get<size_t>()]["primitives"][0]; }

    // The node's mesh: world positions (its translation and scale applied, in doubles), colours, indices.
    struct Mesh {
        std::vector<glm::dvec3> positions;
        std::vector<std::vector<double>> colors;
        std::vector<uint32_t> indices;
    };
    Mesh mesh(const std::string& name) const {
        const json& n = node(name);
        const json& prim = primitive(n);
        Mesh m;
        const glm::dvec3 t = n.contains("translation") ? glm::dvec3(n["translation"][0], n["translation"][1], n["translation"][2]) : glm::dvec3(0.0);
        const glm::dvec3 s = n.contains("scale") ? glm::dvec3(n["scale"][0], n["scale"][1], n["scale"][2]) : glm::dvec3(1.0);
        const size_t pos = prim["attributes"]["POSITION"], col = prim["attributes"]["COLOR_0"], idx = prim["indices"];
        for (size_t i = 0; i < count(pos); ++i) {
            const std::vector<double> q = element(pos, i);
            m.positions.emplace_back(t.x + s.x * q[0], t.y + s.y * q[1], t.z + s.z * q[2]);
            m.colors.push_back(element(col, i));
        }
        for (size_t i = 0; i < count(idx); ++i) m.indices.push_back(static_cast<uint32_t>(element(idx, i)[0]));
        return m;
    }
};

// Each triangle rotated to start at its smallest index: its corners and winding, not its start.
std::vector<uint32_t> canonical_triangles(const std::vector<uint32_t>& idx) {
    std::vector<uint32_t> out;
    for (size_t t = 0; t + 2 < idx.size(); t += 3) {
        const uint32_t* c = &idx[t];
        const size_t first = c[0] <= c[1] && c[0] <= c[2] ? 0 : c[1] <= c[2] ? 1 : 2;
        for (size_t k = 0; k < 3; ++k) out.push_back(c[(first + k) % 3]);
    }
    return out;
}

const Tile& built(const Terrain& terrain, TileKey key) {
    static std::map<TileKey, Tile> tiles;
    auto it = tiles.find(key);
    if (it == tiles.end()) {
        BuildContext ctx;
        it = tiles.emplace(key, build_tile(terrain, key, ctx)).first;
    }
    return it->second;
}

// A level-0 tile of the small world with trees or sheep.
TileKey tile_with_objects(const Terrain& terrain) {
    for (int64_t x = 0; x < 64; ++x)
        for (const Instance& i : built(terrain, {0, x, 0}).objects.items)
            if (i.kind != ModelKind::Cloud) return {0, x, 0};
    return {0, 0, 0};
}

} // namespace

TEST(CompressedContent, AMeshoptTileDecodesToTheUncompressedTilesTrianglesAndColours) {
    const Terrain terrain(test::small_world());
    const ImplicitTileset ts(terrain, 9);
    for (const TileKey key : {tile_with_objects(terrain), TileKey{2, -1, 1}, TileKey{4, 0, -1}}) {
        SCOPED_TRACE(describe(key));
        const Tile& tile = built(terrain, key);
        const std::vector<uint8_t> plain_glb = tile_glb(tile, ts.content_options(key.level, TileCompression::None));
        const std::vector<uint8_t> packed_glb = tile_glb(tile, ts.content_options(key.level, TileCompression::Meshopt));
        EXPECT_LT(packed_glb.size(), plain_glb.size());
        const DecodedGlb plain(plain_glb), packed(packed_glb);
        const json& used = packed.j["extensionsRequired"];
        EXPECT_NE(std::find(used.begin(), used.end(), "EXT_meshopt_compression"), used.end());
        EXPECT_NE(std::find(used.begin(), used.end(), "KHR_mesh_quantization"), used.end());
        EXPECT_FALSE(plain.j.contains("extensionsRequired")) << "the uncompressed form needs nothing beyond glTF 2.0";
        for (const char* name : {"terrain", "water"}) {
            if (!plain.has_node(name)) continue;
            SCOPED_TRACE(name);
            const DecodedGlb::Mesh a = plain.mesh(name), b = packed.mesh(name);
            ASSERT_EQ(canonical_triangles(a.indices), canonical_triangles(b.indices))
                << "the same triangles, in the same order and winding (meshopt's index codec may start one at another corner)";
            ASSERT_EQ(a.positions.size(), b.positions.size());
            const json& scale = packed.node(name)["scale"];
            const glm::dvec3 half(scale[0].get<double>() / 2, scale[1].get<double>() / 2, scale[2].get<double>() / 2);
            for (size_t v = 0; v < a.positions.size(); ++v) {
                for (int c = 0; c < 3; ++c) ASSERT_LE(std::abs(a.positions[v][c] - b.positions[v][c]), half[c]) << "vertex " << v << " axis " << c;
                for (int c = 0; c < 3; ++c) ASSERT_LE(std::abs(a.colors[v][c] - b.colors[v][c]), 0.5 / 255 + 0.5 / 65535) << "vertex " << v;
            }
        }
        // Trees and sheep: as many, where they were (the filters are lossy, within millimetres).
        for (const json& n : plain.j["nodes"]) {
            if (!n.contains("extensions")) continue;
            const std::string name = n["name"];
            const json& pa = n["extensions"]["EXT_mesh_gpu_instancing"]["attributes"];
            const json& qa = packed.node(name)["extensions"]["EXT_mesh_gpu_instancing"]["attributes"];
            ASSERT_EQ(plain.count(pa["TRANSLATION"]), packed.count(qa["TRANSLATION"])) << name;
            for (size_t i = 0; i < plain.count(pa["TRANSLATION"]); ++i) {
                const auto t0 = plain.element(pa["TRANSLATION"], i), t1 = packed.element(qa["TRANSLATION"], i);
                const auto r0 = plain.element(pa["ROTATION"], i), r1 = packed.element(qa["ROTATION"], i);
                const auto s0 = plain.element(pa["SCALE"], i), s1 = packed.element(qa["SCALE"], i);
                for (int c = 0; c < 3; ++c) EXPECT_NEAR(t0[c], t1[c], 0.01) << name << " " << i;
                // q and -q are one rotation (the filter may store either), and the decoded
                // shorts are unit to 1e-5: the angle between them, under 0.1°.
                double dot = 0, norm = 0;
                for (int c = 0; c < 4; ++c) dot += r0[c] * r1[c], norm += r1[c] * r1[c];
                EXPECT_GT(std::abs(dot) / std::sqrt(norm), std::cos(0.1 * 3.14159265358979 / 360.0)) << name << " " << i;
                for (int c = 0; c < 3; ++c) EXPECT_NEAR(s0[c], s1[c], 1e-3 * s0[c]) << name << " " << i;
            }
        }
    }
}

TEST(CompressedContent, NeighboursSharedBorderVerticesDecodeToTheSamePlaceBitForBit) {
    const Terrain terrain(test::small_world());
    const ImplicitTileset ts(terrain, 9);
    // Along x and along z, at two levels.
    for (const auto& [a, b, along_x] : {std::tuple(TileKey{0, 0, 0}, TileKey{0, 1, 0}, true), std::tuple(TileKey{0, 2, -1}, TileKey{0, 2, 0}, false),
                                        std::tuple(TileKey{3, -1, 0}, TileKey{3, 0, 0}, true)}) {
        SCOPED_TRACE(describe(a) + " | " + describe(b));
        const DecodedGlb ga(tile_glb(built(terrain, a), ts.content_options(a.level, TileCompression::Meshopt)));
        const DecodedGlb gb(tile_glb(built(terrain, b), ts.content_options(b.level, TileCompression::Meshopt)));
        const double edge = along_x ? static_cast<double>(b.x) * built(terrain, b).size_m : static_cast<double>(b.z) * built(terrain, b).size_m;
        const auto on_edge = [&](const DecodedGlb& g) {
            std::set<std::tuple<double, double, double>> s;
            for (const glm::dvec3& p : g.mesh("terrain").positions)
                if ((along_x ? p.x : p.z) == edge) s.emplace(p.x, p.y, p.z);
            return s;
        };
        const auto ea = on_edge(ga), eb = on_edge(gb);
        EXPECT_GT(ea.size(), 2u) << "the shared border has vertices in both";
        EXPECT_EQ(ea, eb) << "the same places, to the last bit";
    }
}

TEST(CompressedContent, UrlsNameTheWorldTheGeneratorTheRootAndTheEncoding) {
    const Terrain terrain(test::small_world(7)), other(test::small_world(8));
    const ImplicitTileset ts(terrain, 9), ts6(terrain, 6), ts_other(other, 9);
    const std::string world = hash_hex(params_hash(terrain.params()));
    EXPECT_EQ(ts.content_id(TileCompression::Meshopt), world + "-g" + std::to_string(kGeneratorVersion) + "-r9-" + encoding_name(TileCompression::Meshopt));
    EXPECT_EQ(encoding_name(TileCompression::Meshopt), "meshopt" + std::to_string(kTileGlbEncoding));
    EXPECT_EQ(ts.subtree_id(), world + "-g" + std::to_string(kGeneratorVersion) + "-r9-all");
    std::set<std::string> ids = {ts.content_id(TileCompression::Meshopt), ts.content_id(TileCompression::None), ts6.content_id(TileCompression::Meshopt),
                                 ts_other.content_id(TileCompression::Meshopt)};
    EXPECT_EQ(ids.size(), 4u) << "another encoding, root or world is another URL";
    EXPECT_EQ(ts.content_path({9, 256, 255}, TileCompression::Meshopt), "tiles/" + ts.content_id(TileCompression::Meshopt) + "/9/256/255.glb");
    TilesetCoverage c;
    c.region = {0, 3, 0, 3};
    c.level_max = 2;
    const ImplicitTileset part(terrain, 9, c);
    EXPECT_NE(part.subtree_id(), ts.subtree_id()) << "what a subtree holds depends on the coverage";
    EXPECT_EQ(part.content_id(TileCompression::Meshopt), ts.content_id(TileCompression::Meshopt)) << "a tile's bytes do not";
    const json t = json::parse(ts.tileset_json());
    EXPECT_EQ(t["root"]["content"]["uri"], "tiles/" + ts.content_id(TileCompression::Meshopt) + "/{level}/{x}/{y}.glb");
    EXPECT_EQ(t["root"]["implicitTiling"]["subtrees"]["uri"], "subtrees/" + ts.subtree_id() + "/{level}/{x}/{y}.subtree");
}

TEST(CompressedContent, AGeoreferenceIsTheRootsEastNorthUpFrameAndNothingElseChanges) {
    // On the equator at the prime meridian: east is +y, north +z, up +x of the Earth's frame.
    const std::array<double, 16> m = east_north_up_to_ecef({0.0, 0.0, 0.0});
    const std::array<double, 16> want = {0, 1, 0, 0, 0, 0, 1, 0, 1, 0, 0, 0, 6378137.0, 0, 0, 1};
    for (size_t k = 0; k < 16; ++k) EXPECT_NEAR(m[k], want[k], 1e-9) << k;
    const std::array<double, 16> pole = east_north_up_to_ecef({90.0, 0.0, 100.0});
    EXPECT_NEAR(pole[14], 6356752.314245 + 100.0, 1e-3) << "the polar radius, and the height above it";
    const std::array<double, 16> g = east_north_up_to_ecef({51.5, -0.12, 30.0});
    for (int a = 0; a < 3; ++a)
        for (int b = 0; b < 3; ++b) {
            double dot = 0;
            for (int k = 0; k < 3; ++k) dot += g[static_cast<size_t>(4 * a + k)] * g[static_cast<size_t>(4 * b + k)];
            EXPECT_NEAR(dot, a == b ? 1.0 : 0.0, 1e-12) << "an orthonormal frame";
        }

    const Terrain terrain(test::small_world());
    TilesetDelivery placed;
    placed.georeference = Georeference{51.5, -0.12, 30.0};
    const ImplicitTileset local(terrain, 9), globe(terrain, 9, placed);
    const json a = json::parse(local.tileset_json()), b = json::parse(globe.tileset_json());
    EXPECT_FALSE(a["root"].contains("transform"));
    EXPECT_TRUE(a["asset"]["extras"]["patchwork"]["georeference"].is_null());
    ASSERT_TRUE(b["root"].contains("transform"));
    for (size_t k = 0; k < 16; ++k) EXPECT_DOUBLE_EQ(b["root"]["transform"][k].get<double>(), g[k]);
    EXPECT_EQ(b["asset"]["extras"]["patchwork"]["georeference"]["latitude_deg"], 51.5);
    json a_rest = a, b_rest = b;
    b_rest["root"].erase("transform");
    a_rest["asset"]["extras"]["patchwork"].erase("georeference");
    b_rest["asset"]["extras"]["patchwork"].erase("georeference");
    EXPECT_EQ(a_rest, b_rest) << "the boxes, errors, URLs and contents are the same";
}
