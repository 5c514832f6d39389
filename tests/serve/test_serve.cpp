// patchwork serve: the request router (serve/request_path.hpp), a pure function of the target
// and the tileset, and the server in-process (serve/tile_server.hpp) on a loopback port: its
// answers, concurrent clients, the write-back. The network's deadlines and caps, the limits and
// the operators' endpoints have files of their own here; the spec-level, abuse and load checks
// of a running server are in tests/tiles3d (Node).
#include "support/test_support.hpp"
#include "serve/running_server.hpp"

#include "serve/request_path.hpp"
#include "serve/tile_server.hpp"

#include "patchwork/build_tile.hpp"
#include "patchwork/error.hpp"
#include "patchwork/tile_cache.hpp"
#include "patchwork/tile_glb.hpp"
#include "tiles3d/implicit_tileset.hpp"

#include <gtest/gtest.h>
#include <httplib.h>
#include <nlohmann/json.hpp>

#include <algorithm>
#include <atomic>
#include <cstring>
#include <thread>

using namespace patchwork;

using test::RunningServer;

namespace {

serve::ServerOptions test_options() { return test::server_options(); }

} // namespace

TEST(Tiles3d, TheRouterNamesOnlyWhatTheTilesetHoldsAndRefusesTraversal) {
    const Terrain terrain(test::small_world());
    const ImplicitTileset ts(terrain, 9);
    using serve::RouteKind;
    const auto route = [&](std::string_view target, std::string_view decoded = {}) {
        return serve::route_request(target, decoded.empty() ? target : decoded, ts);
    };
    EXPECT_EQ(route("/tileset.json").kind, RouteKind::Tileset);
    EXPECT_EQ(route("/tiles/1/0/0.glb").kind, RouteKind::Tile);
    EXPECT_EQ(route("/tiles/9/511/0.glb").kind, RouteKind::Tile);
    EXPECT_EQ(route("/subtrees/5/31/0.subtree").kind, RouteKind::Subtree);
    EXPECT_EQ(route("//tiles/1/0/0.glb").kind, RouteKind::Tile) << "3d-tiles-renderer's joined URLs";
    EXPECT_EQ(route("//etc/passwd").file, "etc/passwd") << "a name looked up among the web files, never a path opened";
    const serve::Route idx = route("/");
    EXPECT_EQ(idx.kind, RouteKind::WebFile);
    EXPECT_EQ(idx.file, "index.html");
    EXPECT_EQ(route("/vendor/three/build/three.module.js").file, "vendor/three/build/three.module.js");
    struct Case {
        std::string_view target;
        std::string_view decoded;
        int status;
    };
    for (const Case& c : std::initializer_list<Case>{
             {"/../etc/passwd", {}, 400},
             {"/%2e%2e/etc/passwd", "/../etc/passwd", 400},
             {"/tiles/..%2f..%2fetc/passwd", "/tiles/../../etc/passwd", 400},
             {"/a/./b", {}, 400},
             {"/web\\..\\x", {}, 400},
             {"/x%00y", std::string_view("/x\0y", 4), 400},
             {"/%252e%252e/", "/%2e%2e/", 400},
             {"http://example.com/tileset.json", "/tileset.json", 400},
             {"/tiles/abc/0/0.glb", {}, 400},
             {"/tiles/1/-1/0.glb", {}, 400},
             {"/tiles/01/0/0.glb", {}, 400},
             {"/tiles/+1/0/0.glb", {}, 400},
             {"/tiles/1/0/99999999999999999999999.glb", {}, 400},
             {"/tiles/1/0/0.png", {}, 404},
             {"/tiles/10/0/0.glb", {}, 404},
             {"/tiles/1/2/0.glb", {}, 404},
             {"/tiles/0/0/0.glb", {}, 404},
             {"/tiles/1/0.glb", {}, 404},
             {"/subtrees/3/0/0.subtree", {}, 404},
             {"/subtrees/10/0/0.subtree", {}, 404},
         }) {
        const serve::Route r = route(c.target, c.decoded);
        EXPECT_EQ(r.kind, RouteKind::Refused) << c.target;
        EXPECT_EQ(r.status, c.status) << c.target << ": " << r.reason;
        EXPECT_FALSE(r.reason.empty());
        EXPECT_EQ(r.reason.find('\n'), std::string::npos) << "one line";
    }
}

TEST(Serve, AnswersTilesetTilesAndSubtreesWithStableETagsAndRefusesTheRest) {
    const WorldParams p = test::small_world();
    RunningServer s(p, test_options());
    httplib::Client c("127.0.0.1", s.port);
    auto ts = c.Get("/tileset.json");
    ASSERT_TRUE(ts);
    EXPECT_EQ(ts->status, 200);
    const nlohmann::json j = nlohmann::json::parse(ts->body);
    EXPECT_EQ(j["asset"]["version"], "1.1");
    EXPECT_EQ(ts->get_header_value("Cache-Control"), "no-cache");

    // Tile (depth 6, x 33, y 31) is world tile L0 (1, 0) under root level 6.
    const TileKey key = s.tileset.world_key({6, 33, 31});
    EXPECT_EQ(key, (TileKey{0, 1, 0}));
    BuildContext ctx;
    const Tile tile = build_tile(s.terrain, key, ctx);
    auto r = c.Get("/tiles/6/33/31.glb");
    ASSERT_TRUE(r);
    ASSERT_EQ(r->status, 200) << r->body;
    EXPECT_EQ(r->get_header_value("Content-Type"), "model/gltf-binary");
    const std::vector<uint8_t> want = tile_glb(tile, s.tileset.content_options(key.level));
    EXPECT_EQ(r->body, std::string(want.begin(), want.end())) << "the same bytes as tile_glb of a fresh build";
    // The ETag names these bytes: their hash.
    const std::string etag = "\"" + hash_hex(hash_bytes(want.data(), want.size())) + "\"";
    EXPECT_EQ(r->get_header_value("ETag"), etag);
    EXPECT_NE(r->get_header_value("Cache-Control").find("immutable"), std::string::npos);
    auto again = c.Get("/tiles/6/33/31.glb", {{"If-None-Match", etag}});
    ASSERT_TRUE(again);
    EXPECT_EQ(again->status, 304);
    EXPECT_TRUE(again->body.empty());

    auto sub = c.Get("/subtrees/5/16/15.subtree");
    ASSERT_TRUE(sub);
    EXPECT_EQ(sub->status, 200);
    EXPECT_EQ(sub->body.substr(0, 4), "subt");

    for (const char* bad : {"/tiles/7/0/0.glb", "/tiles/x/0/0.glb", "/nope", "/%2e%2e/%2e%2e/etc/passwd"}) {
        auto b = c.Get(bad);
        ASSERT_TRUE(b) << bad;
        EXPECT_TRUE(b->status == 400 || b->status == 404) << bad << " " << b->status;
        EXPECT_EQ(std::count(b->body.begin(), b->body.end(), '\n'), 1) << b->body;
    }
    auto post = c.Post("/tileset.json", "x", "text/plain");
    ASSERT_TRUE(post);
    EXPECT_EQ(post->status, 405);
}

TEST(Serve, SixtyFourClientsGetOnly200Or503AndAlwaysTheSameBytes) {
    WorldParams p = test::small_world();
    serve::ServerOptions o = test_options();
    o.source.queue_capacity = 4;  // small, so some clients hear 503
    RunningServer s(p, o);
    // Each client walks the same 24 tiles from a different start, so tiles are asked for
    // concurrently by several clients.
    std::vector<std::string> paths;
    for (uint64_t x = 0; x < 6; ++x)
        for (uint64_t y = 0; y < 4; ++y) paths.push_back("/tiles/6/" + std::to_string(30 + x) + "/" + std::to_string(30 + y) + ".glb");
    std::mutex m;
    std::map<std::string, std::string> bodies;
    std::atomic<int> ok{0}, busy{0}, other{0}, dropped{0}, mismatched{0};
    std::vector<std::thread> clients;
    for (int k = 0; k < 64; ++k)
        clients.emplace_back([&, k] {
            httplib::Client c("127.0.0.1", s.port);
            c.set_read_timeout(60, 0);
            for (size_t n = 0; n < paths.size(); ++n) {
                const std::string& path = paths[(n + static_cast<size_t>(k) * 5) % paths.size()];
                for (int attempt = 0; attempt < 200; ++attempt) {
                    auto r = c.Get(path);
                    if (!r) {
                        ++dropped;
                        break;
                    }
                    if (r->status == 503) {
                        ++busy;
                        EXPECT_EQ(r->get_header_value("Retry-After"), "1");
                        std::this_thread::sleep_for(std::chrono::milliseconds(10));
                        continue;
                    }
                    if (r->status != 200) {
                        ++other;
                        break;
                    }
                    ++ok;
                    std::lock_guard lock(m);
                    auto [it, fresh] = bodies.emplace(path, r->body);
                    if (!fresh && it->second != r->body) ++mismatched;
                    break;
                }
            }
        });
    for (std::thread& t : clients) t.join();
    EXPECT_EQ(dropped, 0);
    EXPECT_EQ(other, 0);
    EXPECT_EQ(mismatched, 0);
    EXPECT_EQ(ok, 64 * static_cast<int>(paths.size()));
    EXPECT_EQ(bodies.size(), paths.size());
    EXPECT_EQ(s.server.source_stats().generated, paths.size()) << "one build per tile, however many asked at once";
}

TEST(Serve, GeneratedTilesAreWrittenBackToTheCacheAndServedFromItNextTime) {
    const WorldParams p = test::small_world();
    test::TempDir dir;
    serve::ServerOptions o = test_options();
    o.source.cache_path = (dir.path() / "tiles.sqlite").string();
    std::string first;
    {
        RunningServer s(p, o);
        httplib::Client c("127.0.0.1", s.port);
        for (const char* path : {"/tiles/6/32/32.glb", "/tiles/4/8/7.glb"}) {
            auto r = c.Get(path);
            ASSERT_TRUE(r);
            ASSERT_EQ(r->status, 200);
            if (first.empty()) first = r->body;
        }
    }
    {
        TileCache cache(o.source.cache_path, p, TileCache::Mode::ReadOnly);
        EXPECT_EQ(cache.count(), 2u);
    }
    RunningServer s(p, o);
    httplib::Client c("127.0.0.1", s.port);
    auto r = c.Get("/tiles/6/32/32.glb");
    ASSERT_TRUE(r);
    EXPECT_EQ(r->body, first);
    EXPECT_EQ(s.server.source_stats().from_cache, 1u);
    EXPECT_EQ(s.server.source_stats().generated, 0u);
}

TEST(Serve, ACacheOfAnotherWorldIsRefusedAtStart) {
    test::TempDir dir;
    const std::string path = (dir.path() / "other.sqlite").string();
    { TileCache other(path, test::small_world(8), TileCache::Mode::ReadWrite); }
    const WorldParams p = test::small_world(7);
    const Terrain terrain(p);
    const ImplicitTileset ts(terrain, 6);
    serve::ServerOptions o = test_options();
    o.source.cache_path = path;
    EXPECT_THROW(serve::TileServer(ts, terrain, o), patchwork::Error);
}

TEST(Serve, APortAlreadyServedIsRefusedNotShared) {
    // With SO_REUSEPORT a second server could bind the port and take half of its connections.
    const WorldParams p = test::small_world();
    RunningServer first(p, test_options());
    const Terrain terrain(p);
    const ImplicitTileset ts(terrain, 6);
    serve::ServerOptions o = test_options();
    o.network.port = first.port;
    serve::TileServer second(ts, terrain, o);
    EXPECT_THROW(second.bind(), patchwork::Error);
}
