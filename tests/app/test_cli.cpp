// The patchwork command line: outputs, exit codes and messages for bad input.
#include "support/test_support.hpp"

#include "scene/image_heightfield.hpp"
#include "tile/image_mesher.hpp"
#include "patchwork/stl.hpp"

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>
#include <stb_image_write.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <set>
#include <sstream>

using namespace patchwork;

TEST(Cli, TileJsonHasTheDocumentedKeys) {
    std::string out;
    ASSERT_EQ(test::run_patchwork("tile --x 0 --z 0 --json", out), 0) << out;
    for (const char* key : {"\"x\"", "\"z\"", "\"vertices\"", "\"triangles\"", "\"border_vertices\"", "\"max_error_m\"",
                            "\"rms_error_m\"", "\"stage_ms\"", "\"hash\"", "\"heights\"", "\"mesh\""})
        EXPECT_NE(out.find(key), std::string::npos) << key << " missing in " << out;
}

TEST(Cli, JsonOutputParsesEvenForAPathWithAQuoteAndABackslash) {
    test::TempDir dir;
    // A file name with '"' and '\\' in it: printf-built JSON broke on both.
    const std::filesystem::path image = dir.path() / "odd \"name\" \\ here.png";
    const int w = 17, h = 13;
    std::vector<unsigned char> px(w * h);
    for (int k = 0; k < w * h; ++k) px[k] = static_cast<unsigned char>((k * 37) % 251);
    ASSERT_TRUE(stbi_write_png(image.c_str(), w, h, 1, px.data(), w));
    std::string out;
    ASSERT_EQ(test::run_patchwork("mesh-image --max-error 0.01 --json --image '" + image.string() + "'", out), 0) << out;
    const nlohmann::json j = nlohmann::json::parse(out);  // throws (fails the test) on invalid JSON
    EXPECT_EQ(j.at("image").get<std::string>(), image.string());
    EXPECT_GT(j.at("triangles").get<int>(), 0);
    ASSERT_EQ(test::run_patchwork("tile --x 3 --z -2 --json", out), 0) << out;
    const nlohmann::json t = nlohmann::json::parse(out);
    EXPECT_EQ(t.at("hash").get<std::string>().size(), 16u);
    EXPECT_EQ(t.at("z").get<int>(), -2);
}

// The command meshes in an arena whose scheduler it starts while the image decodes
// (scheduler_head_start.hpp): its STL must be the library's mesh, byte for byte, on a map large
// enough for several blocks on every core.
TEST(Cli, MeshImageWritesTheMeshTheLibraryMakes) {
    test::TempDir dir;
    const std::filesystem::path image = dir.path() / "hills.png", stl = dir.path() / "hills.stl";
    const int w = 300, h = 170;
    std::vector<unsigned char> px(w * h);
    for (int y = 0; y < h; ++y)
        for (int x = 0; x < w; ++x) px[y * w + x] = static_cast<unsigned char>(128 + 100 * std::sin(x * 0.045) * std::cos(y * 0.06 + x * 0.01));
    ASSERT_TRUE(stbi_write_png(image.c_str(), w, h, 1, px.data(), w));
    std::string out;
    ASSERT_EQ(test::run_patchwork("mesh-image --max-error 0.004 --image '" + image.string() + "' --out '" + stl.string() + "'", out), 0) << out;
    std::ifstream f(stl, std::ios::binary);
    const std::string written((std::istreambuf_iterator<char>(f)), std::istreambuf_iterator<char>());

    const ImageHeightfield img = load_heightfield_image(image.string());
    const ImageMesh m = mesh_image(img.view(), 0.004, 0);
    ASSERT_GT(m.indices.size(), 3u * 500);
    std::ostringstream expected;
    write_binary_stl(expected, m.positions, m.indices);
    EXPECT_EQ(written.size(), expected.str().size());
    EXPECT_TRUE(written == expected.str()) << "the command's STL differs from the library's mesh";
}

TEST(Cli, ExportWritesTheRegionFilesAndNoTemporaries) {
    test::TempDir dir;
    std::string out;
    ASSERT_EQ(test::run_patchwork("export --region 0:1,0:0 --format obj --out '" + dir.path().string() + "' --set tile.samples=65 --set tile.size_m=64", out), 0) << out;
    for (const char* f : {"heightfield.obj", "heightfield.mtl", "water.obj", "water.mtl"})
        EXPECT_TRUE(std::filesystem::exists(dir.path() / f)) << f;
    for (const auto& e : std::filesystem::directory_iterator(dir.path()))
        EXPECT_EQ(e.path().string().find(".tmp-"), std::string::npos) << e.path();
    EXPECT_NE(out.find(dir.path().string()), std::string::npos) << "export prints where it wrote";
}

TEST(Cli, PerTileExportWritesOneFilePerTile) {
    test::TempDir dir;
    std::string out;
    ASSERT_EQ(test::run_patchwork("export --region -1:0,2:2 --out '" + dir.path().string() + "' --per-tile --threads 2 --set tile.samples=33", out), 0) << out;
    EXPECT_TRUE(std::filesystem::exists(dir.path() / "tile_-1_2.obj"));
    EXPECT_TRUE(std::filesystem::exists(dir.path() / "tile_0_2.mtl"));
}

TEST(Cli, BadArgumentsGiveAOneLineReasonAndExitStatus2) {
    std::string out;
    EXPECT_EQ(test::run_patchwork("tile --x 0", out), 2);
    EXPECT_NE(out.find("'tile' needs --z"), std::string::npos) << out;
    EXPECT_NE(out.find("usage: patchwork tile --x TX --z TZ"), std::string::npos) << out;  // the usage line follows the reason
    EXPECT_EQ(test::run_patchwork("tile", out), 2);
    EXPECT_NE(out.find("'tile' needs --x and --z"), std::string::npos) << out;
    EXPECT_EQ(test::run_patchwork("tile --x zero --z 0", out), 2);
    EXPECT_NE(out.find("expected an integer"), std::string::npos) << out;
    EXPECT_EQ(test::run_patchwork("export --region 1:0,0:0 --out /tmp/x", out), 2);
    EXPECT_NE(out.find("X0 > X1"), std::string::npos) << out;
    EXPECT_EQ(test::run_patchwork("tile --x 0 --z 0 --bogus", out), 2);
    EXPECT_NE(out.find("--bogus"), std::string::npos) << out;
    EXPECT_EQ(test::run_patchwork("frobnicate", out), 2);
}

TEST(Cli, BadWorldValuesNameTheKeyAndExitNonZero) {
    std::string out;
    EXPECT_EQ(test::run_patchwork("tile --x 0 --z 0 --set tile.samples=0", out), 1);
    EXPECT_NE(out.find("tile.samples"), std::string::npos) << out;
    EXPECT_EQ(test::run_patchwork("tile --x 0 --z 0 --set noise.gain=nan", out), 1);
    EXPECT_NE(out.find("noise.gain"), std::string::npos) << out;
    EXPECT_EQ(test::run_patchwork("tile --x 0 --z 0 --set unknown.key=1", out), 1);
    EXPECT_NE(out.find("unknown.key"), std::string::npos) << out;
    EXPECT_EQ(test::run_patchwork("tile --x 0 --z 0 --world /no/such/world.toml", out), 1);
    EXPECT_NE(out.find("/no/such/world.toml"), std::string::npos) << out;
}

TEST(Cli, SeedChangesTheTileAndWorldFilesAreRead) {
    test::TempDir dir;
    const std::string world = (dir.path() / "w.toml").string();
    std::ofstream(world) << "seed = 42\n[tile]\nsamples = 65\nsize_m = 64.0\n";
    std::string a, b, c;
    ASSERT_EQ(test::run_patchwork("tile --x 0 --z 0 --json --world '" + world + "'", a), 0) << a;
    ASSERT_EQ(test::run_patchwork("tile --x 0 --z 0 --json --world '" + world + "' --seed 42", b), 0) << b;
    ASSERT_EQ(test::run_patchwork("tile --x 0 --z 0 --json --world '" + world + "' --seed 43", c), 0) << c;
    const auto hash = [](const std::string& s) { return s.substr(s.find("\"hash\"")); };
    EXPECT_EQ(hash(a), hash(b));
    EXPECT_NE(hash(a), hash(c));
}

TEST(Cli, HeightfieldFromAMissingImageIsAClearError) {
    test::TempDir dir;
    std::string out;
    EXPECT_EQ(test::run_patchwork("heightfield --image /no/such.png --out '" + dir.path().string() + "'", out), 1);
    EXPECT_NE(out.find("/no/such.png"), std::string::npos) << out;
    EXPECT_EQ(test::run_patchwork("heightfield --image x.png --scale 1,2 --out '" + dir.path().string() + "'", out), 2);
    EXPECT_NE(out.find("--scale"), std::string::npos) << out;
}

// Every command's --help is generated from its option declarations: it names every option the
// command accepts, each of them is accepted, and one it does not list is refused.
TEST(Cli, EveryCommandsHelpListsTheOptionsItAccepts) {
    const std::map<std::string, std::vector<std::string>> expected = {
        {"tile", {"--x", "--z", "--level", "--json"}},
        {"export", {"--region", "--out", "--format", "--per-tile", "--instancing", "--quantize", "--compression", "--levels", "--root-level",
                    "--no-viewer", "--georeference", "--gzip", "--shard", "--from-cache", "--quiet", "--verify", "--regenerate", "--view", "--look-at", "--fov", "--size", "--pixel-error", "--view-distance",
                    "--threads"}},
        {"heightfield", {"--image", "--out", "--scale", "--color"}},
        {"mesh-image", {"--image", "--max-error", "--max-triangles", "--out", "--json"}},
        {"models", {"--out"}},
        {"bake", {"--region", "--cache", "--levels", "--threads", "--shard", "--force-new", "--quiet", "--content"}},
        {"bench", {"--quick", "--sizes", "--tiles", "--level", "--csv", "--plot"}},
        {"render", {"--out", "--mode", "--size", "--camera", "--look-at", "--above-ground", "--fov", "--region", "--spp", "--bounces",
                    "--view-distance", "--pixel-error"}},
        {"serve", {"--cache", "--cache-only", "--bind", "--port", "--threads", "--io-threads", "--root-level", "--region", "--levels",
                   "--queue", "--builds-per-client", "--connections", "--head-timeout", "--idle-timeout", "--memory-mb", "--web-root",
                   "--access-log", "--trusted-proxy", "--compression", "--georeference"}},
        {"cache verify", {"--regenerate"}},
        {"cache merge", {"--require-complete"}},
    };
    for (const auto& [cmd, options] : expected) {
        SCOPED_TRACE(cmd);
        std::string help;
        ASSERT_EQ(test::run_patchwork(cmd + " --help", help), 0) << help;
        EXPECT_EQ(help.rfind("usage: patchwork " + cmd, 0), 0u) << help;
        std::set<std::string> listed;  // "  --name" at the start of a line of the options list
        std::istringstream lines(help);
        for (std::string line; std::getline(lines, line);)
            if (line.rfind("  --", 0) == 0) listed.insert(line.substr(2, line.find(' ', 2) - 2));
        std::set<std::string> want(options.begin(), options.end());
        if (cmd.rfind("cache", 0) != 0) want.insert({"--world", "--seed", "--set"});
        EXPECT_EQ(listed, want) << help;
        // Each listed option is known: the refusal names the unknown word after it (eaten as its
        // value or not, one is left), and the command does not run.
        for (const std::string& o : listed) {
            std::string out;
            EXPECT_EQ(test::run_patchwork(cmd + " " + o + " --bogus-option --bogus-option", out), 2) << o << ": " << out;
            EXPECT_NE(out.find("unknown option '--bogus-option'"), std::string::npos) << o << ": " << out;
        }
        std::string out;
        EXPECT_EQ(test::run_patchwork(cmd + " --not-an-option", out), 2) << out;
        EXPECT_NE(out.find("unknown option '--not-an-option'"), std::string::npos) << out;
    }
}

// --help wins wherever it is an option, even after a bad value; as another option's value it is
// that value (a --set value of --help is a value).
TEST(Cli, HelpIsAnOptionOnlyWhereItIsNotAValue) {
    std::string out;
    EXPECT_EQ(test::run_patchwork("tile --x abc --help", out), 0) << out;
    EXPECT_EQ(out.rfind("usage: patchwork tile", 0), 0u) << out;
    EXPECT_EQ(test::run_patchwork("tile -h", out), 0) << out;
    EXPECT_EQ(out.rfind("usage: patchwork tile", 0), 0u) << out;
    for (const char* value : {"--set --help", "--set=--help", "--world --help"}) {
        EXPECT_EQ(test::run_patchwork(std::string("tile --x 0 --z 0 ") + value, out), 1) << value << ": " << out;
        EXPECT_EQ(out.find("usage:"), std::string::npos) << value << ": " << out;
        EXPECT_NE(out.find("--help"), std::string::npos) << value << ": " << out;  // named as the bad value
    }
}

TEST(Cli, BenchQuickPrintsEveryStageAndItsCsvHasEveryColumn) {
    test::TempDir dir;
    const std::string csv = (dir.path() / "b.csv").string();
    std::string out;
    ASSERT_EQ(test::run_patchwork("bench --quick --sizes --tiles 3 --csv '" + csv + "'", out), 0) << out;
    for (const char* s : {"heights", "fields", "border", "mesh", "shade", "water", "scatter", "finish", "tiles/s", "growth"})
        EXPECT_NE(out.find(s), std::string::npos) << s << " missing in\n" << out;
    std::ifstream in(csv);
    std::string header, line;
    std::getline(in, header);
    EXPECT_EQ(header, "section,name,value,unit");
    std::set<std::string> names;
    int tile_rows = 0;
    while (std::getline(in, line)) {
        EXPECT_EQ(std::count(line.begin(), line.end(), ','), 3) << line;
        names.insert(line.substr(0, line.find(',', line.find(',') + 1)));
        tile_rows += line.rfind("tile_ms,", 0) == 0;
    }
    EXPECT_EQ(tile_rows, 3) << "one tile_ms row per tile";
    for (const char* key : {"stage,heights", "stage,mesh", "tile,median", "tile,p95", "throughput,single_thread", "throughput,all_threads",
                            "throughput,parallel_efficiency", "tile,triangles", "tile,objects", "sizes,exponent", "memory,peak_rss"})
        EXPECT_TRUE(names.count(key)) << key;
}

TEST(Cli, TileRefusesALevelOutsideTheQuadtreeAndBuildsOneInside) {
    std::string out;
    EXPECT_EQ(test::run_patchwork("tile --x 0 --z 0 --level 13", out), 2);
    EXPECT_NE(out.find("--level"), std::string::npos) << out;
    EXPECT_EQ(test::run_patchwork("tile --x 0 --z 0 --level -1", out), 2);
    EXPECT_EQ(test::run_patchwork("tile --x 0 --z 0 --level 3 --json", out), 0);
    EXPECT_NE(out.find("\"level\": 3"), std::string::npos) << out;
}

TEST(Cli, TileJsonCountsTheObjectsByKind) {
    std::string out;
    ASSERT_EQ(test::run_patchwork("tile --x 0 --z 0 --json", out), 0);
    for (const char* key : {"\"fields\"", "\"hedgerow_trees\"", "\"trees\"", "\"sheep\"", "\"clouds\""}) EXPECT_NE(out.find(key), std::string::npos) << key;
}

TEST(Cli, ExportViewWritesTheStitchedCutAndRefusesBadViews) {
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

TEST(Cli, MeshImageMeetsItsBoundOnTheReferenceTileWithHmmsTriangleCount) {
    const std::string path = PATCHWORK_SOURCE_DIR "/data-files/heightmaps/ref-tile257.png";
    std::string out;
    test::TempDir dir;
    const std::string stl = (dir.path() / "m.stl").string();
    ASSERT_EQ(test::run_patchwork("mesh-image --image '" + path + "' --max-error 0.005 --json --out '" + stl + "'", out), 0) << out;
    for (const char* key : {"\"triangles\"", "\"vertices\"", "\"max_error\"", "\"rms_error\"", "\"mesh_ms\""})
        EXPECT_NE(out.find(key), std::string::npos) << key;
    const auto number = [&](const std::string& key) { return std::stod(out.substr(out.find("\"" + key + "\": ") + key.size() + 4)); };
    EXPECT_LE(number("max_error"), 0.005);
    EXPECT_LE(number("triangles"), 1.1 * 3620);  // hmm's count at -e 0.005
    // A binary STL: 80-byte header, count, 50 bytes per triangle.
    std::ifstream f(stl, std::ios::binary | std::ios::ate);
    ASSERT_TRUE(f);
    EXPECT_EQ(static_cast<double>(f.tellg()), 84.0 + 50.0 * number("triangles"));
}
