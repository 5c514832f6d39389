// Files: OBJ round trip, image loading and its errors, atomic writes.
#include "patchwork/atomic_file.hpp"
#include "patchwork/build_tile.hpp"
#include "patchwork/color_space.hpp"
#include "patchwork/error.hpp"
#include "tile/grid_mesh.hpp"
#include "scene/image_heightfield.hpp"
#include "patchwork/obj.hpp"

#include "support/test_support.hpp"

#include <gtest/gtest.h>

#include <bit>
#include <fstream>

#include <stb_image_write.h>

using namespace patchwork;

namespace {

std::string load_error(const std::string& path) {
    try {
        load_heightfield_image(path);
    } catch (const Error& e) {
        return e.what();
    }
    return "";
}

} // namespace

TEST(Obj, ATileWrittenAndParsedBackIsTheSameMesh) {
    test::TempDir dir;
    BuildContext ctx;
    const Tile tile = build_tile(WorldParams{}, TileCoord{1, -2}, ctx);
    const glm::dvec3 offset(256.0, 0.0, 512.0);
    {
        AtomicFile obj((dir.path() / "t.obj").string()), mtl((dir.path() / "t.mtl").string());
        const PlacedMesh pm{&tile.terrain, offset};
        ObjWriteOptions opt;
        opt.mtl_file_name = "t.mtl";
        write_obj(obj.stream(), mtl.stream(), {&pm, 1}, opt);
        obj.commit();
        mtl.commit();
    }
    const ObjData d = read_obj((dir.path() / "t.obj").string());
    ASSERT_EQ(d.positions.size(), tile.terrain.positions.size());
    ASSERT_EQ(d.indices.size(), tile.terrain.indices.size());
    // Positions round-trip bit for bit; faces come back with the same corners and normals.
    std::multiset<std::array<uint32_t, 9>> want, got;
    auto bits = [](float v) { return std::bit_cast<uint32_t>(v); };
    for (size_t k = 0; k < tile.terrain.indices.size(); k += 3) {
        std::array<uint32_t, 9> w{}, g{};
        for (int c = 0; c < 3; ++c) {
            const glm::vec3& p = tile.terrain.positions[tile.terrain.indices[k + c]];
            const glm::vec3 q(float(offset.x + p.x), float(offset.y + p.y), float(offset.z + p.z));
            w[3 * c] = bits(q.x), w[3 * c + 1] = bits(q.y), w[3 * c + 2] = bits(q.z);
            const glm::vec3& r = d.positions[d.indices[k + c]];
            g[3 * c] = bits(r.x), g[3 * c + 1] = bits(r.y), g[3 * c + 2] = bits(r.z);
        }
        want.insert(w);
        got.insert(g);
    }
    EXPECT_EQ(want, got);
    for (size_t f = 0; f < d.face_material.size(); ++f) EXPECT_EQ(d.face_material[f].rfind("c_", 0), 0u);
    std::ifstream mtl(dir.path() / "t.mtl");
    std::string text((std::istreambuf_iterator<char>(mtl)), {});
    EXPECT_NE(text.find("newmtl " + d.face_material[0]), std::string::npos);
}

TEST(Obj, SharedBorderVerticesOfARegionAreWelded) {
    BuildContext ctx;
    const WorldParams p = test::small_world();
    const Tile a = build_tile(p, TileCoord{0, 0}, ctx), b = build_tile(p, TileCoord{1, 0}, ctx);
    std::ostringstream obj, mtl;
    const PlacedMesh pm[2] = {{&a.terrain, {0, 0, 0}}, {&b.terrain, {p.tile.size_m, 0, 0}}};
    const ObjWriteResult r = write_obj(obj, mtl, pm, {"x.mtl"});
    size_t shared = 0;
    for (const auto& v : a.terrain.positions) shared += v.x == static_cast<float>(p.tile.size_m);
    EXPECT_EQ(r.vertices, a.terrain.positions.size() + b.terrain.positions.size() - shared);
}

TEST(Obj, MaterialColoursAreLinearAsObjReadersTakeThem) {
    // One triangle of sRGB (128, 64, 255): Kd holds its linear values, the name keeps sRGB.
    TileMesh m;
    m.positions = {{0, 0, 0}, {1, 0, 0}, {0, 0, 1}};
    m.indices = {0, 2, 1};
    m.face_normals = {{0, 1, 0}};
    m.face_colors = {{128, 64, 255}};
    std::ostringstream obj, mtl;
    const PlacedMesh pm{&m, {0, 0, 0}};
    write_obj(obj, mtl, {&pm, 1}, {"x.mtl"});
    const std::string text = mtl.str();
    const size_t at = text.find("\nKd ");
    ASSERT_NE(at, std::string::npos) << text;
    double r = 0, g = 0, b = 0;
    ASSERT_EQ(std::sscanf(text.c_str() + at + 1, "Kd %lf %lf %lf", &r, &g, &b), 3) << text;
    EXPECT_NEAR(r, 0.215861, 2e-6);  // ((128/255 + 0.055) / 1.055)^2.4
    EXPECT_NEAR(g, 0.051269, 2e-6);
    EXPECT_NEAR(b, 1.0, 1e-9);
    EXPECT_EQ(srgb8_to_linear(0), 0.0f);
    EXPECT_NEAR(srgb8_to_linear(10), 10 / 255.0 / 12.92, 1e-7) << "the linear segment near black";
}

TEST(Images, SixteenBitReferenceHeightmapLoadsWithFullPrecision) {
    const std::string path = PATCHWORK_SOURCE_DIR "/data-files/heightmaps/ref-tile257.png";
    const ImageHeightfield img = load_heightfield_image(path);
    EXPECT_EQ(img.width, 257);
    EXPECT_EQ(img.height, 257);
    EXPECT_EQ(img.bit_depth, 16);
    std::set<float> distinct(img.values.begin(), img.values.end());
    EXPECT_GT(distinct.size(), 256u) << "16-bit data must not be reduced to 8 bits";
}

TEST(Images, EightBitImagesLoadAndMeshAsAFullGrid) {
    test::TempDir dir;
    const int w = 9, h = 7;
    std::vector<unsigned char> px(w * h);
    for (int y = 0; y < h; ++y)
        for (int x = 0; x < w; ++x) px[y * w + x] = static_cast<unsigned char>(x * 20 + y * 5);
    const std::string path = (dir.path() / "g.png").string();
    ASSERT_TRUE(stbi_write_png(path.c_str(), w, h, 1, px.data(), w));
    const ImageHeightfield img = load_heightfield_image(path);
    ASSERT_EQ(img.width, w);
    EXPECT_EQ(img.bit_depth, 8);
    EXPECT_FLOAT_EQ(img.at(3, 2), (3 * 20 + 2 * 5) / 255.0f);
    const TileMesh m = grid_mesh(img.width, img.height, img.values, {2.0, 10.0, 3.0},
                                 ColorMapper(ColorMode::Height, {0, 1, 10, 0, 10}));
    EXPECT_EQ(m.triangle_count(), static_cast<size_t>(2 * (w - 1) * (h - 1)));
    EXPECT_FLOAT_EQ(m.positions[2 * w + 3].x, 6.0f);
    EXPECT_FLOAT_EQ(m.positions[2 * w + 3].z, 6.0f);
    for (const auto& n : m.face_normals) EXPECT_GT(n.y, 0.0f);
}

TEST(Images, MissingUnreadableAndTinyImagesGiveClearErrors) {
    test::TempDir dir;
    EXPECT_NE(load_error((dir.path() / "none.png").string()).find("cannot open image"), std::string::npos);
    const std::string text = (dir.path() / "text.png").string();
    std::ofstream(text) << "this is not a PNG";
    EXPECT_NE(load_error(text).find("not a readable image"), std::string::npos);
    const std::string tiny = (dir.path() / "tiny.png").string();
    const unsigned char one = 7;
    ASSERT_TRUE(stbi_write_png(tiny.c_str(), 1, 1, 1, &one, 1));
    EXPECT_NE(load_error(tiny).find("is 1x1: a heightfield image must be 2 .."), std::string::npos);
}

TEST(AtomicFiles, NothingAppearsUnderTheRealNameUntilCommit) {
    test::TempDir dir;
    const auto target = dir.path() / "out.txt";
    {
        AtomicFile f(target.string());
        f.stream() << "half";
        EXPECT_FALSE(std::filesystem::exists(target));
    }  // destroyed without commit: the temporary file is removed too
    EXPECT_TRUE(std::filesystem::is_empty(dir.path()));
    AtomicFile g(target.string());
    g.stream() << "whole";
    g.commit();
    std::ifstream in(target);
    std::string s;
    in >> s;
    EXPECT_EQ(s, "whole");
    EXPECT_THROW(AtomicFile((dir.path() / "no" / "such" / "dir.txt").string()), Error);
}
