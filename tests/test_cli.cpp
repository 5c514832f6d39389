// The patchwork command line: outputs, exit codes and messages for bad input.
#include "test_support.hpp"

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>
#include <stb_image_write.h>

#include <algorithm>
#include <fstream>
#include <set>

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
    EXPECT_NE(out.find("--x and --z"), std::string::npos) << out;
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

TEST(Cli, EveryCommandHasHelp) {
    for (const char* cmd : {"tile", "export", "heightfield"}) {
        std::string out;
        EXPECT_EQ(test::run_patchwork(std::string(cmd) + " --help", out), 0);
        EXPECT_NE(out.find("usage: patchwork"), std::string::npos) << out;
        EXPECT_NE(out.find("--set"), std::string::npos);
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
    while (std::getline(in, line)) {
        EXPECT_EQ(std::count(line.begin(), line.end(), ','), 3) << line;
        names.insert(line.substr(0, line.find(',', line.find(',') + 1)));
    }
    for (const char* key : {"stage,heights", "stage,mesh", "tile,median", "tile,p95", "throughput,single_thread", "throughput,all_threads",
                            "throughput,parallel_efficiency", "tile,triangles", "tile,objects", "sizes,exponent", "memory,peak_rss"})
        EXPECT_TRUE(names.count(key)) << key;
}
