// The server's limits for public use: serving only a baked cache, bounds on the region and the
// levels served, and the per-client cap on builds in progress (the client named by a trusted
// proxy's X-Forwarded-For, and only then).
#include "support/test_support.hpp"
#include "serve/running_server.hpp"

#include "patchwork/build_tile.hpp"
#include "patchwork/tile_cache.hpp"
#include "patchwork/tile_codec.hpp"
#include "patchwork/tile_glb.hpp"

#include <gtest/gtest.h>
#include <httplib.h>

#include <string>
#include <vector>

using namespace patchwork;
using test::RawConnection;
using test::RunningServer;

namespace {

std::string get(const std::string& path, const std::string& extra = {}) {
    return "GET " + path + " HTTP/1.1\r\nHost: t\r\n" + extra + "\r\n";
}

// Level-0 tile (x, z) under root level 6 as a request path.
std::string tile_path(const RunningServer& s, int64_t x, int64_t z) {
    return s.tile(6, static_cast<uint64_t>(x + 32), static_cast<uint64_t>(31 - z));
}

} // namespace

TEST(ServeLimits, CacheOnlyServesWhatTheCacheHoldsAnd404sTheRestWithoutBuildingOrWriting) {
    const WorldParams p = test::small_world();
    test::TempDir dir;
    const std::string path = (dir.path() / "baked.sqlite").string();
    const Terrain terrain(p);
    std::vector<Tile> baked;
    {
        TileCache cache(path, p, TileCache::Mode::ReadWrite);
        std::vector<std::pair<TileKey, std::vector<uint8_t>>> rows;
        for (const TileKey k : {TileKey{0, 0, 0}, TileKey{0, 1, 0}}) {
            BuildContext ctx;
            baked.push_back(build_tile(terrain, k, ctx));
            rows.emplace_back(k, encode_tile(baked.back()));
        }
        cache.put(rows);
    }
    serve::ServerOptions o = test::server_options();
    o.source.cache_path = path;
    o.source.cache_only = true;
    RunningServer s(p, o);
    httplib::Client c("127.0.0.1", s.port);
    for (size_t k = 0; k < baked.size(); ++k) {
        const auto r = c.Get(tile_path(s, baked[k].key.x, baked[k].key.z));
        ASSERT_TRUE(r);
        ASSERT_EQ(r->status, 200) << r->body;
        const std::vector<uint8_t> want = tile_glb(baked[k], s.tileset.content_options(0));
        EXPECT_EQ(r->body, std::string(want.begin(), want.end()));
    }
    const auto missing = c.Get(tile_path(s, 5, 5));
    ASSERT_TRUE(missing);
    EXPECT_EQ(missing->status, 404);
    EXPECT_NE(missing->body.find("not in the cache"), std::string::npos) << missing->body;
    EXPECT_EQ(s.server.source_stats().generated, 0u) << "nothing is built";
    EXPECT_EQ(s.server.source_stats().missing, 1u);
    TileCache after(path, p, TileCache::Mode::ReadOnly);
    EXPECT_EQ(after.count(), 2u) << "nothing is written";
}

TEST(ServeLimits, OutsideTheRegionOrTheLevelsServedEveryTileIs404) {
    TilesetCoverage coverage;
    coverage.region = {0, 1, 0, 1};
    coverage.level_min = 0, coverage.level_max = 1;
    RunningServer s(test::small_world(), test::server_options(), 6, coverage);
    httplib::Client c("127.0.0.1", s.port);
    const auto inside = c.Get(tile_path(s, 1, 1));
    ASSERT_TRUE(inside);
    EXPECT_EQ(inside->status, 200);
    for (const std::string& outside : {tile_path(s, 2, 0), tile_path(s, -1, 0), tile_path(s, 0, 5),
                                       s.tile(4, 8, 7)}) {  // level 2, over the region: beyond the levels
        const auto r = c.Get(outside);
        ASSERT_TRUE(r) << outside;
        EXPECT_EQ(r->status, 404) << outside << ": " << r->body;
    }
    EXPECT_EQ(s.server.source_stats().generated, 1u) << "only the tile inside was built";
    const auto ts = c.Get("/tileset.json");
    ASSERT_TRUE(ts);
    EXPECT_EQ(ts->status, 200);
}

TEST(ServeLimits, OneClientPastItsShareOfBuildsGets429WhileAnotherIsServed) {
    serve::ServerOptions o = test::server_options();
    o.source.threads = 1;
    o.source.builds_per_client = 2;
    o.trusted_proxies = {"127.0.0.1"};
    RunningServer s(test::small_world(), o);
    // Twelve distinct tiles nobody has built, pipelined: read at once, so the first two are
    // being built when the others arrive.
    std::string greedy, other;
    for (int x = 0; x < 12; ++x) greedy += get(tile_path(s, x, 3));
    for (int x = 0; x < 2; ++x) other += get(tile_path(s, x, 9), "X-Forwarded-For: 198.51.100.7\r\n");
    RawConnection a(s.port), b(s.port);
    a.send(greedy);
    b.send(other);
    int ok = 0, too_many = 0;
    for (int k = 0; k < 12; ++k) {
        const std::string r = a.read_response(60);
        const int status = test::status_of(r);
        if (status == 200) ++ok;
        if (status == 429) {
            ++too_many;
            EXPECT_EQ(test::header_of(r, "Retry-After"), "1");
            EXPECT_NE(test::body_of(r).find("this client has 2 tiles being built"), std::string::npos) << r;
        }
    }
    EXPECT_EQ(ok, 2);
    EXPECT_EQ(too_many, 10);
    for (int k = 0; k < 2; ++k) EXPECT_EQ(test::status_of(b.read_response(60)), 200) << "another client, as the proxy names it, has its own share";
    EXPECT_EQ(s.server.source_stats().too_many, 10u);
}

TEST(ServeLimits, XForwardedForCountsOnlyFromATrustedProxy) {
    serve::ServerOptions o = test::server_options();
    o.source.threads = 1;
    o.source.builds_per_client = 1;
    RunningServer s(test::small_world(), o);  // no trusted proxy: the header is the client's say-so
    // Eight tiles, each claiming another client, pipelined: read at once, so the first is being
    // built while the others are routed. (With two, a loop descheduled for the millisecond a
    // tile takes could see the first build done before the second request.)
    std::string claims;
    for (int x = 0; x < 8; ++x) claims += get(tile_path(s, x, 12), "X-Forwarded-For: 192.0.2." + std::to_string(x + 1) + "\r\n");
    RawConnection a(s.port);
    a.send(claims);
    int ok = 0, too_many = 0;
    for (int k = 0; k < 8; ++k) {
        const int status = test::status_of(a.read_response(60));
        ok += status == 200, too_many += status == 429;
    }
    EXPECT_GE(ok, 1);
    EXPECT_GE(too_many, 6) << "all are 127.0.0.1, whatever they claim: one build at a time";
    EXPECT_EQ(ok + too_many, 8);
}
