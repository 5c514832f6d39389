// What an operator runs the server with: the access log (one line a request), /healthz,
// /metrics in the Prometheus text format, and /height, the ground under world points.
#include "support/test_support.hpp"
#include "serve/ground_heights.hpp"
#include "serve/running_server.hpp"

#include <gtest/gtest.h>
#include <httplib.h>
#include <nlohmann/json.hpp>

#include <algorithm>
#include <cstring>
#include <fstream>
#include <map>
#include <optional>
#include <regex>
#include <sstream>
#include <string>
#include <vector>

using namespace patchwork;
using test::RunningServer;

namespace {

// The value of the sample `name` (labels included, as written) in a Prometheus page.
std::optional<double> sample(const std::string& page, const std::string& name) {
    std::istringstream lines(page);
    for (std::string line; std::getline(lines, line);)
        if (line.rfind(name + " ", 0) == 0) return std::stod(line.substr(name.size() + 1));
    return std::nullopt;
}

} // namespace

TEST(ServeOperations, TheAccessLogHasOneLineARequestWithTimeClientMethodPathStatusBytesAndMilliseconds) {
    test::TempDir dir;
    serve::ServerOptions o = test::server_options();
    o.access_log = (dir.path() / "access.log").string();
    size_t tile_bytes = 0;
    std::string tile;
    {
        RunningServer s(test::small_world(), o);
        tile = s.tile(6, 33, 31);
        httplib::Client c("127.0.0.1", s.port);
        ASSERT_TRUE(c.Get("/healthz"));
        const auto t = c.Get(s.tile(6, 33, 31), {{"X-Forwarded-For", "203.0.113.5"}});  // not a trusted proxy: ignored
        ASSERT_TRUE(t);
        tile_bytes = t->body.size();
        ASSERT_TRUE(c.Get("/no such file"));
        ASSERT_TRUE(c.Head("/tileset.json"));
        test::RawConnection raw(s.port);  // refused by the connection itself: no method or path to trust
        raw.send("NOT HTTP\r\n\r\n");
        ASSERT_EQ(test::status_of(raw.read_response(5)), 400);
    }  // stopped: the log is flushed and closed
    std::ifstream in(o.access_log);
    std::vector<std::string> lines;
    for (std::string line; std::getline(in, line);) lines.push_back(line);
    ASSERT_EQ(lines.size(), 5u);
    const std::regex format(R"(^\d{4}-\d\d-\d\dT\d\d:\d\d:\d\d\.\d{3}Z 127\.0\.0\.1 (GET|HEAD|-) (\S+) (\d{3}) (\d+) \d+\.\d{3}$)");
    const std::vector<std::tuple<std::string, std::string, std::string>> want = {
        {"/healthz", "200", "3"}, {tile, "200", std::to_string(tile_bytes)}, {"/no%20such%20file", "400", ""}, {"/tileset.json", "200", "0"},
        {"-", "400", ""}};
    for (size_t k = 0; k < lines.size(); ++k) {
        std::smatch m;
        ASSERT_TRUE(std::regex_match(lines[k], m, format)) << lines[k];
        EXPECT_EQ(m[2], std::get<0>(want[k])) << lines[k];
        EXPECT_EQ(m[3], std::get<1>(want[k])) << lines[k];
        if (!std::get<2>(want[k]).empty()) {
            EXPECT_EQ(m[4], std::get<2>(want[k])) << lines[k] << " (a HEAD sends no body)";
        }
    }
}

TEST(ServeOperations, HealthzAnswersOkAndMetricsCountRequestsTilesAndBuilds) {
    RunningServer s(test::small_world(), test::server_options());
    httplib::Client c("127.0.0.1", s.port);
    const auto h = c.Get("/healthz");
    ASSERT_TRUE(h);
    EXPECT_EQ(h->status, 200);
    EXPECT_EQ(h->body, "ok\n");
    for (int k = 0; k < 3; ++k) ASSERT_EQ(c.Get(s.tile(6, 33, 31))->status, 200);
    ASSERT_EQ(c.Get(s.tile(6, 99, 0))->status, 404);
    const auto m = c.Get("/metrics");
    ASSERT_TRUE(m);
    EXPECT_EQ(m->status, 200);
    EXPECT_EQ(m->get_header_value("Content-Type"), "text/plain; version=0.0.4; charset=utf-8");
    const std::string& page = m->body;
    EXPECT_EQ(sample(page, "patchwork_http_requests_total{status=\"200\"}"), 4.0) << page;
    EXPECT_EQ(sample(page, "patchwork_http_requests_total{status=\"404\"}"), 1.0);
    EXPECT_EQ(sample(page, "patchwork_tiles_served_total{source=\"built\"}"), 1.0);
    EXPECT_EQ(sample(page, "patchwork_tiles_served_total{source=\"memory\"}"), 2.0);
    EXPECT_EQ(sample(page, "patchwork_tiles_built_total"), 1.0);
    EXPECT_EQ(sample(page, "patchwork_generation_queue_depth"), 0.0);
    EXPECT_EQ(sample(page, "patchwork_tile_build_seconds_count"), 1.0);
    EXPECT_EQ(sample(page, "patchwork_tile_build_seconds_bucket{le=\"+Inf\"}"), 1.0);
    EXPECT_GT(sample(page, "patchwork_tile_build_seconds_sum").value_or(0), 0.0);
    EXPECT_GE(sample(page, "patchwork_open_connections").value_or(0), 1.0);
    // The exposition format: every sample's metric has its HELP and TYPE before it, buckets
    // are cumulative, and each line is a comment or `name{labels} value`.
    std::map<std::string, int> declared;
    double last_bucket = -1;
    std::istringstream lines(page);
    const std::regex line_format(R"(^[a-z_]+(\{[a-z_]+="[^"]*"\})? [0-9.e+-]+$)");
    for (std::string line; std::getline(lines, line);) {
        if (line.rfind("# HELP ", 0) == 0 || line.rfind("# TYPE ", 0) == 0) {
            ++declared[line.substr(7, line.find(' ', 7) - 7)];
            continue;
        }
        EXPECT_TRUE(std::regex_match(line, line_format)) << line;
        std::string name = line.substr(0, line.find_first_of("{ "));
        for (const char* suffix : {"_bucket", "_sum", "_count"})
            if (declared.count(name) == 0 && name.size() > std::strlen(suffix) && name.compare(name.size() - std::strlen(suffix), std::string::npos, suffix) == 0)
                name.resize(name.size() - std::strlen(suffix));
        EXPECT_EQ(declared[name], 2) << line;
        if (line.rfind("patchwork_tile_build_seconds_bucket", 0) == 0) {
            const double v = std::stod(line.substr(line.rfind(' ') + 1));
            EXPECT_GE(v, last_bucket) << line;
            last_bucket = v;
        }
    }
}

TEST(ServeOperations, HeightAnswersTheGroundUnderEachPointAndNamesAMalformedOne) {
    RunningServer s(test::small_world(), test::server_options());
    httplib::Client c("127.0.0.1", s.port);
    // Over land and over the sea (the ground there is the water surface), commas and semicolons
    // percent-encoded as URLSearchParams writes them in the second request.
    const std::vector<std::pair<double, double>> points = {{128.0, 128.0}, {-4000.5, 2500.25}, {15000.0, -9000.0}};
    const double water = s.terrain.params().water.level_m;
    for (const std::string& query : {std::string("/height?at=128,128;-4000.5,2500.25;15000,-9000"),
                                     std::string("/height?at=128%2C128%3B-4000.5%2C2500.25%3B15000%2C-9000")}) {
        const auto r = c.Get(query);
        ASSERT_TRUE(r);
        ASSERT_EQ(r->status, 200) << r->body;
        EXPECT_EQ(r->get_header_value("Content-Type"), "application/json");
        const nlohmann::json j = nlohmann::json::parse(r->body);
        ASSERT_EQ(j["ground_m"].size(), points.size());
        EXPECT_EQ(j["water_m"].get<double>(), water);
        for (size_t k = 0; k < points.size(); ++k) {
            const double h = s.terrain.height_at_m(points[k].first, points[k].second);
            EXPECT_EQ(j["terrain_m"][k].get<double>(), h) << k;
            EXPECT_EQ(j["ground_m"][k].get<double>(), std::max(h, water)) << k;
        }
    }
    for (const auto& [query, reason] : std::vector<std::pair<std::string, std::string>>{
             {"/height", "needs at=X,Z"},
             {"/height?at=1,2;3", "point 2 '3' is not X,Z"},
             {"/height?at=1,nan", "point 1 '1,nan' is not X,Z"},
             {"/height?at=2e9,0", "within ±1e9"},
             {"/height?at=1,2;", "point 2 '' is not X,Z"},
             {"/height?at=1x,2", "point 1"}}) {
        const auto r = c.Get(query);
        ASSERT_TRUE(r);
        EXPECT_EQ(r->status, 400) << query;
        EXPECT_NE(r->body.find(reason), std::string::npos) << query << ": " << r->body;
    }
    std::string many = "/height?at=0,0";
    for (size_t k = 1; k <= serve::kMaxHeightPoints; ++k) many += ";0,0";
    const auto r = c.Get(many);
    ASSERT_TRUE(r);
    EXPECT_EQ(r->status, 400);
    EXPECT_NE(r->body.find("at most 1024 points"), std::string::npos) << r->body;
}
