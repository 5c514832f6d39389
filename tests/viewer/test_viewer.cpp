// The viewer, headless under Xvfb on Mesa's software OpenGL: a screenshot with sky above and
// land below, and streaming that loads and drops tiles over a long flight with bounded memory.
#include "support/test_support.hpp"

#include <gtest/gtest.h>

#include <stb_image.h>

#include <cstdlib>
#include <fstream>
#include <memory>
#include <sstream>
#include <unistd.h>

using namespace patchwork;

namespace {

// xvfb-run with its own display range per test process: CTest runs tests in parallel, and two
// xvfb-run -a starting at the same number can race for it.
//
// Under AddressSanitizer (scripts/sanitize.sh) the viewer runs with leak detection off: Mesa's
// driver leaks a few bytes and is unloaded at exit, so LeakSanitizer cannot even name the module
// to suppress. Every other ASan and UBSan check stays on.
std::string xvfb() {
    const char* asan = std::getenv("ASAN_OPTIONS");
    const std::string env = asan ? "env ASAN_OPTIONS='" + std::string(asan) + ":detect_leaks=0' " : "";
    return env + "xvfb-run -a -n " + std::to_string(100 + ::getpid() % 800);
}

double number(const std::string& json, const std::string& key) {
    const size_t at = json.find("\"" + key + "\": ");
    if (at == std::string::npos) return -1.0;
    return std::stod(json.substr(at + key.size() + 4));
}

} // namespace

TEST(Viewer, AnAutopilotFlightShowsSkyAboveAndLandBelowAndStreamsTiles) {
    ASSERT_EQ(std::system("command -v xvfb-run >/dev/null 2>&1"), 0) << "xvfb-run missing: scripts/setup.sh installs xvfb";
    test::TempDir dir;
    const std::string shot = (dir.path() / "shot.png").string(), stats = (dir.path() / "stats.json").string();
    // 200 frames at 45 m a frame: 9 km, about 35 tiles of 256 m.
    const std::string cmd = xvfb() + " -s '-screen 0 800x600x24' '" PATCHWORK_VIEWER "' --frames 200 --autopilot --autopilot-speed 45 --wait-for-tiles "
                            "--width 480 --height 270 --radius 900 --screenshot '" + shot + "' --stats-json '" + stats + "' 2>&1";
    ASSERT_EQ(std::system(cmd.c_str()), 0);

    int w = 0, h = 0, c = 0;
    std::unique_ptr<unsigned char, void (*)(void*)> px(stbi_load(shot.c_str(), &w, &h, &c, 3), &stbi_image_free);
    ASSERT_TRUE(px) << "no screenshot";
    ASSERT_EQ(w, 480);
    const auto mean = [&](int y0, int y1) {
        double r = 0, g = 0, b = 0;
        for (int y = y0; y < y1; ++y)
            for (int x = 0; x < w; ++x) {
                const unsigned char* p = px.get() + (static_cast<size_t>(y) * w + x) * 3;
                r += p[0], g += p[1], b += p[2];
            }
        const double n = static_cast<double>(y1 - y0) * w;
        return std::array<double, 3>{r / n, g / n, b / n};
    };
    const auto top = mean(0, h / 8), bottom = mean(h - h / 4, h);
    EXPECT_GT(top[2], top[0] + 20) << "the sky (top rows) should be blue";
    EXPECT_GT(std::abs(bottom[2] - top[2]) + std::abs(bottom[1] - top[1]) + std::abs(bottom[0] - top[0]), 60.0)
        << "the bottom rows should be land, not sky";
    double var = 0;
    for (int k = 0; k < w * h * 3; k += 97) var += std::abs(px.get()[k] - px.get()[(k + 4801) % (w * h * 3)]);
    EXPECT_GT(var, 1000.0) << "blank image";

    std::ifstream in(stats);
    std::stringstream ss;
    ss << in.rdbuf();
    const std::string json = ss.str();
    for (const char* key : {"frames", "frame_ms_median", "frame_ms_p99", "upload_ms_p99", "tiles_generated", "tiles_dropped",
                            "peak_tiles_resident", "peak_rss_mb", "distance_m"})
        EXPECT_GE(number(json, key), 0.0) << key << " missing in " << json;
    EXPECT_EQ(number(json, "frames"), 200.0);
    EXPECT_GE(number(json, "distance_m"), 30 * 256.0) << "the path must cross at least 30 tiles";
    // With --wait-for-tiles what is loaded depends on the path only: about 40 tiles are in view
    // at a time, and the flight passes over some 35 tiles' worth of ground.
    EXPECT_GT(number(json, "tiles_generated"), 100.0);
    EXPECT_GT(number(json, "tiles_dropped"), 50.0);
    // Radius 900 m + 225 m margin: about 60 tiles of 256 m within reach; never the whole path.
    EXPECT_LT(number(json, "peak_tiles_resident"), 90.0);
}

TEST(Viewer, BadArgumentsAndMissingShadersGiveClearErrors) {
    std::string out;
    const std::string viewer = PATCHWORK_VIEWER;
    EXPECT_EQ(test::run_command("'" + viewer + "' --frames zero", out), 2);
    EXPECT_NE(out.find("--frames"), std::string::npos) << out;
    EXPECT_EQ(test::run_command("PATCHWORK_SHADER_DIR=/nonexistent " + xvfb() + " '" + viewer + "' --frames 1", out), 1);
    EXPECT_NE(out.find("/nonexistent/world.vert"), std::string::npos) << out;
}

TEST(Viewer, TheDefaultViewReachesThe30kmHorizonThroughFourOrMoreLevels) {
    ASSERT_EQ(std::system("command -v xvfb-run >/dev/null 2>&1"), 0) << "xvfb-run missing: scripts/setup.sh installs xvfb";
    test::TempDir dir;
    const std::string stats = (dir.path() / "stats.json").string();
    const std::string cmd = xvfb() + " -s '-screen 0 800x600x24' '" PATCHWORK_VIEWER "' --frames 12 --autopilot --wait-for-tiles "
                            "--width 640 --height 360 --mode level --stats-json '" + stats + "' 2>&1";
    ASSERT_EQ(std::system(cmd.c_str()), 0);
    std::ifstream in(stats);
    std::stringstream ss;
    ss << in.rdbuf();
    const std::string json = ss.str();
    EXPECT_GE(number(json, "view_distance_m"), 30000.0) << json;
    EXPECT_LE(number(json, "tiles_drawn"), 600.0) << json;
    EXPECT_GT(number(json, "triangles_drawn"), 0.0) << json;
    EXPECT_LE(number(json, "triangles_drawn"), 1.5e6) << json;
    const size_t at = json.find("\"tiles_per_level\": {");
    ASSERT_NE(at, std::string::npos) << json;
    const std::string per_level = json.substr(at, json.find('}', at) - at);
    int levels = 0;
    for (int level = 0; level <= 12; ++level)
        if (per_level.find("\"" + std::to_string(level) + "\": ") != std::string::npos) ++levels;
    EXPECT_GE(levels, 4) << "tiles_per_level: " << json;
}
