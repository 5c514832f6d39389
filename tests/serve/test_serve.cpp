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
#include <zlib.h>

#include <algorithm>
#include <chrono>
#include <atomic>
#include <cstring>
#include <thread>

using namespace patchwork;

using test::RunningServer;

namespace {

serve::ServerOptions test_options() { return test::server_options(); }

} // namespace

TEST(Tiles3d, TheRouterNamesOnlyWhatTheTilesetHoldsAndRefusesTraversal) {
    const Terrain terrain(test::small_world()), other(test::small_world(8));
    const ImplicitTileset ts(terrain, 9), ts_other(other, 9), ts_root8(terrain, 8);
    using serve::RouteKind;
    const auto route = [&](std::string_view target, std::string_view decoded = {}) {
        return serve::route_request(target, decoded.empty() ? target : decoded, ts);
    };
    const std::string t = "/tiles/" + ts.content_id(TileCompression::Meshopt), plain = "/tiles/" + ts.content_id(TileCompression::None);
    const std::string st = "/subtrees/" + ts.subtree_id();
    EXPECT_EQ(route("/tileset.json").kind, RouteKind::Tileset);
    EXPECT_EQ(route(t + "/1/0/0.glb").kind, RouteKind::Tile);
    EXPECT_EQ(route(t + "/1/0/0.glb").compression, TileCompression::Meshopt);
    EXPECT_EQ(route(plain + "/9/511/0.glb").kind, RouteKind::Tile);
    EXPECT_EQ(route(plain + "/9/511/0.glb").compression, TileCompression::None) << "both encodings, each at its own URL";
    EXPECT_EQ(route(st + "/5/31/0.subtree").kind, RouteKind::Subtree);
    EXPECT_EQ(route("/" + t + "/1/0/0.glb").kind, RouteKind::Tile) << "3d-tiles-renderer's joined URLs";
    EXPECT_EQ(route("//etc/passwd").file, "etc/passwd") << "a name looked up among the web files, never a path opened";
    const serve::Route idx = route("/");
    EXPECT_EQ(idx.kind, RouteKind::WebFile);
    EXPECT_EQ(idx.file, "index.html");
    EXPECT_EQ(route("/vendor/three/build/three.module.js").file, "vendor/three/build/three.module.js");
    struct Case {
        std::string target;
        std::string decoded;
        int status;
    };
    for (const Case& c : std::vector<Case>{
             {"/../etc/passwd", {}, 400},
             {"/%2e%2e/etc/passwd", "/../etc/passwd", 400},
             {"/tiles/..%2f..%2fetc/passwd", "/tiles/../../etc/passwd", 400},
             {"/a/./b", {}, 400},
             {"/web\\..\\x", {}, 400},
             {"/x%00y", std::string("/x\0y", 4), 400},
             {"/%252e%252e/", "/%2e%2e/", 400},
             {"http://example.com/tileset.json", "/tileset.json", 400},
             {t + "/abc/0/0.glb", {}, 400},
             {t + "/1/-1/0.glb", {}, 400},
             {t + "/01/0/0.glb", {}, 400},
             {t + "/+1/0/0.glb", {}, 400},
             {t + "/1/0/99999999999999999999999.glb", {}, 400},
             {t + "/1/0/0.png", {}, 404},
             {t + "/10/0/0.glb", {}, 404},
             {t + "/1/2/0.glb", {}, 404},
             {t + "/0/0/0.glb", {}, 404},
             {t + "/1/0.glb", {}, 404},
             {"/tiles/1/0/0.glb", {}, 404},                                                  // no content id
             {"/tiles/" + ts_other.content_id(TileCompression::Meshopt) + "/1/0/0.glb", {}, 404},  // another world's
             {"/tiles/" + ts_root8.content_id(TileCompression::Meshopt) + "/1/0/0.glb", {}, 404},  // another root's
             {st + "/3/0/0.subtree", {}, 404},
             {st + "/10/0/0.subtree", {}, 404},
             {"/subtrees/" + ts_other.subtree_id() + "/0/0/0.subtree", {}, 404},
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
    auto r = c.Get(s.tile(6, 33, 31));
    ASSERT_TRUE(r);
    ASSERT_EQ(r->status, 200) << r->body;
    EXPECT_EQ(r->get_header_value("Content-Type"), "model/gltf-binary");
    const std::vector<uint8_t> want = tile_glb(tile, s.tileset.content_options(key.level));
    EXPECT_EQ(r->body, std::string(want.begin(), want.end())) << "the same bytes as tile_glb of a fresh build";
    // The ETag names these bytes: their hash.
    const std::string etag = "\"" + hash_hex(hash_bytes(want.data(), want.size())) + "\"";
    EXPECT_EQ(r->get_header_value("ETag"), etag);
    EXPECT_NE(r->get_header_value("Cache-Control").find("immutable"), std::string::npos);
    auto again = c.Get(s.tile(6, 33, 31), {{"If-None-Match", etag}});
    ASSERT_TRUE(again);
    EXPECT_EQ(again->status, 304);
    EXPECT_TRUE(again->body.empty());

    auto sub = c.Get(s.subtree(5, 16, 15));
    ASSERT_TRUE(sub);
    EXPECT_EQ(sub->status, 200);
    EXPECT_EQ(sub->body.substr(0, 4), "subt");

    for (const std::string& bad : {s.tile(7, 0, 0), s.tile(6, 0, 0).replace(s.tile(6, 0, 0).find("/6/0/0"), 6, "/x/0/0"), std::string("/tiles/6/33/31.glb"),
                                   std::string("/nope"), std::string("/%2e%2e/%2e%2e/etc/passwd")}) {
        auto b = c.Get(bad);
        ASSERT_TRUE(b) << bad;
        EXPECT_TRUE(b->status == 400 || b->status == 404) << bad << " " << b->status;
        EXPECT_EQ(std::count(b->body.begin(), b->body.end(), '\n'), 1) << b->body;
    }
    auto post = c.Post("/tileset.json", "x", "text/plain");
    ASSERT_TRUE(post);
    EXPECT_EQ(post->status, 405);
    EXPECT_EQ(post->body, "POST is not served: this server only answers GET and HEAD\n");
    // A long made-up method is named by its first 32 characters only.
    test::RawConnection raw(s.port);
    raw.send(std::string(200, 'X') + " /tileset.json HTTP/1.1\r\nHost: t\r\n\r\n");
    const std::string answer = raw.read_response(5);
    EXPECT_EQ(test::status_of(answer), 405) << answer;
    EXPECT_NE(answer.find(std::string(32, 'X') + "… is not served"), std::string::npos) << answer;
    EXPECT_EQ(answer.find(std::string(33, 'X')), std::string::npos) << answer;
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
        for (uint64_t y = 0; y < 4; ++y) paths.push_back(s.tile(6, 30 + x, 30 + y));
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
        for (const std::string& path : {s.tile(6, 32, 32), s.tile(4, 8, 7)}) {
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
    auto r = c.Get(s.tile(6, 32, 32));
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

namespace {

std::string gunzip(const std::string& gz) {
    z_stream z{};
    EXPECT_EQ(inflateInit2(&z, 15 + 16), Z_OK);
    std::string out(1 << 22, '\0');
    z.next_in = reinterpret_cast<Bytef*>(const_cast<char*>(gz.data()));
    z.avail_in = static_cast<uInt>(gz.size());
    z.next_out = reinterpret_cast<Bytef*>(out.data());
    z.avail_out = static_cast<uInt>(out.size());
    EXPECT_EQ(inflate(&z, Z_FINISH), Z_STREAM_END);
    out.resize(z.total_out);
    inflateEnd(&z);
    return out;
}

} // namespace

TEST(Serve, TheTilesetSubtreesAndTilesAreGzippedForAClientThatAcceptsIt) {
    RunningServer s(test::small_world(), test_options());
    test::RawConnection c(s.port);
    const auto ask = [&](const std::string& path, const std::string& accept) {
        c.send("GET " + path + " HTTP/1.1\r\nHost: t\r\n" + (accept.empty() ? "" : "Accept-Encoding: " + accept + "\r\n") + "\r\n");
        return c.read_response(30);
    };
    for (const std::string& path : {std::string("/tileset.json"), s.subtree(0, 0, 0)}) {
        SCOPED_TRACE(path);
        const std::string plain = ask(path, ""), gz = ask(path, "deflate, gzip;q=0.8"), refused = ask(path, "gzip;q=0, br");
        EXPECT_EQ(test::header_of(plain, "Content-Encoding"), "");
        EXPECT_EQ(test::header_of(gz, "Content-Encoding"), "gzip");
        EXPECT_EQ(test::header_of(refused, "Content-Encoding"), "") << "q=0 refuses it";
        for (const std::string* r : {&plain, &gz}) EXPECT_EQ(test::header_of(*r, "Vary"), "Accept-Encoding");
        EXPECT_EQ(gunzip(test::body_of(gz)), test::body_of(plain));
        EXPECT_NE(test::header_of(gz, "ETag"), test::header_of(plain, "ETag")) << "other bytes, another ETag";
        EXPECT_LT(test::body_of(gz).size(), test::body_of(plain).size());
    }
    // A tile goes out plain the first time; the server gzips it while idle and sends that after.
    const std::string tile = s.tile(6, 33, 31);
    const std::string first = ask(tile, "gzip");
    EXPECT_EQ(test::status_of(first), 200);
    EXPECT_EQ(test::header_of(first, "Vary"), "Accept-Encoding");
    std::string gz;
    for (int k = 0; k < 100 && test::header_of(gz, "Content-Encoding") != "gzip"; ++k) {
        std::this_thread::sleep_for(std::chrono::milliseconds(50));
        gz = ask(tile, "gzip");
    }
    ASSERT_EQ(test::header_of(gz, "Content-Encoding"), "gzip") << "gzipped within five seconds of idling";
    const std::string plain = ask(tile, "");
    EXPECT_EQ(test::header_of(plain, "Content-Encoding"), "");
    EXPECT_EQ(gunzip(test::body_of(gz)), test::body_of(plain));
    EXPECT_EQ(test::body_of(plain), test::body_of(first)) << "the same bytes, however they travel";
}
