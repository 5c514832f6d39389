// patchwork serve: the world as a live 3D Tiles 1.1 source and a web viewer (src/serve).
#include "app/commands.hpp"
#include "app/delivery_options.hpp"
#include "cli/command_line.hpp"
#include "cli/option_values.hpp"

#include "serve/tile_server.hpp"

#include "tiles3d/implicit_tileset.hpp"
#include "patchwork/tile_cache.hpp"

#include <arpa/inet.h>
#include <netinet/in.h>
#include <pthread.h>
#include <signal.h>

#include <algorithm>
#include <atomic>
#include <cerrno>
#include <cinttypes>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <thread>

#ifndef PATCHWORK_WEB_DIR
#define PATCHWORK_WEB_DIR ""
#endif

namespace patchwork::cli {

namespace {

// --trusted-proxy: numeric addresses, separated by commas.
std::vector<std::string> parse_proxies(const std::string& text) {
    std::vector<std::string> out;
    size_t start = 0;
    while (start <= text.size()) {
        const size_t end = std::min(text.find(',', start), text.size());
        const std::string a = text.substr(start, end - start);
        unsigned char bytes[sizeof(in6_addr)];
        if (::inet_pton(AF_INET, a.c_str(), bytes) != 1 && ::inet_pton(AF_INET6, a.c_str(), bytes) != 1)
            throw UsageError("--trusted-proxy " + text + ": '" + a + "' is not a numeric IPv4 or IPv6 address");
        out.push_back(a);
        start = end + 1;
    }
    return out;
}

// What the server offers: the whole root, or --region and --levels within it.
TilesetCoverage coverage_of(const CommandLine& cl, const TileRegion& region, const LevelRange& levels, int root_level) {
    const TileRegion root = ImplicitTileset::root_region_of(root_level);
    TilesetCoverage c;
    c.region = cl.given("region") ? region : root;
    c.level_min = cl.given("levels") ? levels.min : 0;
    c.level_max = cl.given("levels") ? levels.max : root_level - 1;
    if (c.region.x0 < root.x0 || c.region.x1 > root.x1 || c.region.z0 < root.z0 || c.region.z1 > root.z1)
        throw UsageError("--region " + to_string(c.region) + " leaves the tileset's root " + to_string(root) +
                         " (--root-level " + std::to_string(root_level) + "; a larger root level covers more)");
    if (c.level_max > root_level - 1)
        throw UsageError("--levels " + std::to_string(c.level_min) + ":" + std::to_string(c.level_max) + " go beyond level " +
                         std::to_string(root_level - 1) + ", the coarsest under --root-level " + std::to_string(root_level));
    return c;
}

} // namespace

int run_serve(const std::vector<std::string>& argv) {
    CommandLine cl("patchwork", "serve",
                   "Serves the world as an OGC 3D Tiles 1.1 tileset with implicit tiling (QUADTREE) for any 3D Tiles\n"
                   "client (CesiumJS, three.js 3d-tiles-renderer, Cesium for Unreal/Unity), and a web viewer at /. Its\n"
                   "first line is 'listening on http://ADDR:PORT/'. Routes: /tileset.json,\n"
                   "/subtrees/{level}/{x}/{y}.subtree, /tiles/{level}/{x}/{y}.glb (binary glTF: terrain, water, trees\n"
                   "and sheep; implicit level d is world level K-d), the viewer's files, /healthz, /metrics\n"
                   "(Prometheus) and /height?at=X,Z;X,Z (the ground under world points, JSON). Connections cost no thread: slow and idle ones are closed by deadlines. For the\n"
                   "public internet put it behind a TLS front (docs/serving.md). SIGINT or SIGTERM stops it cleanly:\n"
                   "answers in progress go out, builds in progress finish and are written back.\n");
    serve::ServerOptions opt;
    serve::ListenerOptions& net = opt.network;
    opt.source.threads = static_cast<int>(std::max(1u, std::thread::hardware_concurrency()));
    size_t memory_mb = 256;
    int root_level = ImplicitTileset::kDefaultRootLevel;
    TileRegion region;
    LevelRange levels;
    std::string proxies;
    TilesetDelivery delivery;
    opt.web_root = PATCHWORK_WEB_DIR;
    cl.text("cache", opt.source.cache_path, "FILE", "a tile cache (bake's) read first, and generated tiles written back to it");
    cl.flag("cache-only", opt.source.cache_only, "serve only what --cache holds (opened read-only): 404 for the rest, nothing built");
    cl.text("bind", net.bind, "ADDR", "the address to listen on");
    cl.integer("port", net.port, 0, 65535, "N", "the port (0: any free port)");
    cl.integer("threads", opt.source.threads, 1, 1024, "N", "tile generation threads").default_text("one per core");
    cl.integer("io-threads", net.threads, 1, 64, "N", "threads running the network's event loop");
    cl.integer("root-level", root_level, ImplicitTileset::kMinRootLevel, ImplicitTileset::kMaxRootLevel, "K",
               "the root is 2^K x 2^K level-0 tiles centred on the origin (9: 131 km across with 256 m tiles)");
    cl.value("region", region, [](const std::string& t) { return parse_region_option("region", t); }, "X0:X1,Z0:Z1",
             "serve only tiles overlapping the level-0 tiles X0..X1 x Z0..Z1 (404 outside)")
        .default_text("the whole root");
    cl.value("levels", levels, parse_levels, "A:B", "serve only levels A..B (404 for the rest)").default_text("0:K-1");
    cl.integer("queue", opt.source.queue_capacity, 1, 1 << 20, "N", "tiles waiting for generation, at most; past it: 503 + Retry-After");
    cl.integer("builds-per-client", opt.source.builds_per_client, 1, 1 << 20, "N",
               "tiles one client address may have waiting or being built; past it: 429 + Retry-After");
    cl.integer("connections", net.max_connections, 1, 1 << 22, "N",
               "open connections held at most (no thread each; past it new ones wait to be accepted)");
    cl.number("head-timeout", net.head_timeout_s, 0, 3600, "S", "seconds a request's line and headers may take to arrive: then 408");
    cl.number("idle-timeout", net.idle_timeout_s, 0, 86400, "S", "seconds a kept-alive connection may wait idle before it is closed");
    cl.integer("memory-mb", memory_mb, 0, 1 << 20, "M", "recently served tiles kept in memory, in MiB (0: none)");
    cl.text("web-root", opt.web_root, "DIR", "the viewer's files").default_text("the build's web-root/ directory");
    cl.text("access-log", opt.access_log, "FILE|-", "one line a request (time, client, method, path, status, bytes, ms) to FILE or - (stdout)")
        .default_text("none");
    cl.text("trusted-proxy", proxies, "ADDR[,ADDR]",
            "peers (a TLS front) whose X-Forwarded-For names the client, for the per-client cap and the log")
        .default_text("none");
    add_delivery_options(cl, delivery);
    cl.add_world_options();
    if (!cl.parse(argv)) return 0;
    opt.source.memory_bytes = memory_mb << 20;
    if (cl.given("trusted-proxy")) opt.trusted_proxies = parse_proxies(proxies);
    if (opt.source.cache_only && opt.source.cache_path.empty()) throw UsageError("--cache-only needs --cache FILE: the cache to serve");
    if (!opt.access_log.empty() && opt.access_log != "-") {
        // Refused before anything starts, in the command line's words.
        check_output_file("access-log", opt.access_log);
        FILE* f = std::fopen(opt.access_log.c_str(), "a");
        if (!f) throw UsageError("--access-log " + opt.access_log + ": cannot open it for writing: " + std::strerror(errno));
        std::fclose(f);
    }
    if (opt.source.cache_only && !std::filesystem::exists(opt.source.cache_path))
        throw UsageError("--cache " + opt.source.cache_path + ": no such file (--cache-only serves an existing cache)");
    const WorldParams params = cl.world();
    if (!cl.given("web-root") && !opt.web_root.empty() && !std::filesystem::is_directory(opt.web_root)) opt.web_root.clear();
    // SIGINT and SIGTERM are taken by one thread with sigwait, so they must be blocked in
    // every thread: block them before anything starts one.
    sigset_t stop_signals;
    sigemptyset(&stop_signals);
    sigaddset(&stop_signals, SIGINT);
    sigaddset(&stop_signals, SIGTERM);
    pthread_sigmask(SIG_BLOCK, &stop_signals, nullptr);
    ::signal(SIGPIPE, SIG_IGN);  // a client that hangs up mid-answer is not a reason to die

    const Terrain terrain(params);
    const ImplicitTileset tileset(terrain, root_level, coverage_of(cl, region, levels, root_level), delivery);

    serve::TileServer server(tileset, terrain, opt);
    server.bind();
    std::printf("listening on %s\n", server.url().c_str());
    const TilesetCoverage& c = tileset.coverage();
    std::printf("world %s, root level %d (%" PRId64 " tiles across), levels %d..%d of region %s, %s tiles%s, %d generation threads, "
                "queue %zu, %zu builds a client%s%s%s\n",
                hash_hex(params_hash(params)).c_str(), root_level, int64_t{1} << root_level, c.level_min, c.level_max,
                to_string(c.region).c_str(), std::string(to_string(delivery.compression)).c_str(),
                delivery.georeference ? (" at " + std::to_string(delivery.georeference->latitude_deg) + ", " +
                                         std::to_string(delivery.georeference->longitude_deg))
                                            .c_str()
                                      : "",
                opt.source.threads, opt.source.queue_capacity, opt.source.builds_per_client,
                opt.source.cache_path.empty() ? "" : (", cache " + opt.source.cache_path).c_str(), opt.source.cache_only ? " (only)" : "",
                server.web_files() ? "" : ", no web viewer (see --web-root)");
    // The open-files limit can leave room for fewer connections than --connections asks.
    std::printf("holds up to %zu open connections%s\n", server.capacity(),
                server.capacity() < net.max_connections ? " (the open-files hard limit leaves no room for more)" : "");
    std::fflush(stdout);

    std::atomic<bool> done{false};
    std::atomic<int> received{0};
    std::thread watcher([&] {
        // pthread_kill from the main thread below ends the wait when run() returns by itself.
        int signal_number = 0;
        sigwait(&stop_signals, &signal_number);
        if (done.load()) return;
        received = signal_number;
        server.stop();  // drains, even when run() has not begun yet
    });
    server.run();
    done = true;
    if (received.load() == 0) pthread_kill(watcher.native_handle(), SIGTERM);
    watcher.join();

    const serve::ServerStats s = server.stats();
    const serve::TileSourceStats t = server.source_stats();
    std::printf("stopped%s: %" PRIu64 " requests, %" PRIu64 " tiles (%" PRIu64 " from memory, %" PRIu64 " from the cache, %" PRIu64
                " generated, %" PRIu64 " written back), %" PRIu64 " subtrees, %" PRIu64 " not modified, %" PRIu64 " refused, %" PRIu64
                " busy, %" PRIu64 " over the client cap, %" PRIu64 " not in the cache, %" PRIu64 " failed\n",
                received == SIGINT ? " (SIGINT)" : received == SIGTERM ? " (SIGTERM)" : "", s.requests, s.tiles, t.from_memory,
                t.from_cache, t.generated, t.written_back, s.subtrees, s.not_modified, s.refused, s.busy, s.too_many, s.missing, s.failed);
    if (t.not_written_back) std::printf("%" PRIu64 " rows could not be written back to the cache\n", t.not_written_back);
    return 0;
}

} // namespace patchwork::cli
