// patchwork serve: the world as a live 3D Tiles 1.1 source and a web viewer (src/serve).
#include "cli/command_line.hpp"
#include "app/commands.hpp"

#include "serve/tile_server.hpp"

#include "tiles3d/implicit_tileset.hpp"
#include "patchwork/tile_cache.hpp"

#include <pthread.h>
#include <signal.h>

#include <atomic>
#include <chrono>
#include <cinttypes>
#include <cstdio>
#include <filesystem>
#include <thread>

#ifndef PATCHWORK_WEB_DIR
#define PATCHWORK_WEB_DIR ""
#endif

namespace patchwork::cli {

int run_serve(const std::vector<std::string>& argv) {
    CommandLine cl("patchwork", "serve",
                   "Serves the world as an OGC 3D Tiles 1.1 tileset with implicit tiling (QUADTREE) for any 3D Tiles\n"
                   "client (CesiumJS, three.js 3d-tiles-renderer, Cesium for Unreal/Unity), and a web viewer at /. Its\n"
                   "first line is 'listening on http://ADDR:PORT/'. Routes: /tileset.json,\n"
                   "/subtrees/{level}/{x}/{y}.subtree, /tiles/{level}/{x}/{y}.glb (binary glTF: terrain, water, trees\n"
                   "and sheep; implicit level d is world level K-d) and the viewer's files. SIGINT or SIGTERM stops it\n"
                   "cleanly: builds in progress finish and are written back.\n");
    serve::ServerOptions opt;
    opt.bind = "127.0.0.1";
    opt.port = 8080;
    opt.connections = 128;
    opt.source.threads = static_cast<int>(std::max(1u, std::thread::hardware_concurrency()));
    opt.source.queue_capacity = 128;
    size_t memory_mb = 256;
    int root_level = ImplicitTileset::kDefaultRootLevel;
    opt.web_root = PATCHWORK_WEB_DIR;
    cl.text("cache", opt.source.cache_path, "FILE", "a tile cache (bake's) read first, and generated tiles written back to it");
    cl.text("bind", opt.bind, "ADDR", "the address to listen on");
    cl.integer("port", opt.port, 0, 65535, "N", "the port (0: any free port)");
    cl.integer("threads", opt.source.threads, 1, 1024, "N", "tile generation threads").default_text("one per core");
    cl.integer("root-level", root_level, ImplicitTileset::kMinRootLevel, ImplicitTileset::kMaxRootLevel, "K",
               "the root is 2^K x 2^K level-0 tiles centred on the origin (9: 131 km across with 256 m tiles)");
    cl.integer("queue", opt.source.queue_capacity, 1, 1 << 20, "N", "tiles waiting for generation, at most; past it: 503 + Retry-After");
    cl.integer("connections", opt.connections, 1, 4096, "N", "connection threads (a keep-alive connection holds one)");
    cl.integer("memory-mb", memory_mb, 0, 1 << 20, "M", "recently served tiles kept in memory, in MiB (0: none)");
    cl.text("web-root", opt.web_root, "DIR", "the viewer's files").default_text("the build's web-root/ directory");
    cl.add_world_options();
    if (!cl.parse(argv)) return 0;
    opt.source.memory_bytes = memory_mb << 20;
    const WorldParams params = cl.world();
    if (!cl.given("web-root") && !opt.web_root.empty() && !std::filesystem::is_directory(opt.web_root)) opt.web_root.clear();

    // SIGINT and SIGTERM are taken by one thread with sigwait, so they must be blocked in
    // every thread: block them before the server starts any.
    sigset_t stop_signals;
    sigemptyset(&stop_signals);
    sigaddset(&stop_signals, SIGINT);
    sigaddset(&stop_signals, SIGTERM);
    pthread_sigmask(SIG_BLOCK, &stop_signals, nullptr);
    ::signal(SIGPIPE, SIG_IGN);  // a client that hangs up mid-answer is not a reason to die

    const Terrain terrain(params);
    const ImplicitTileset tileset(terrain, root_level);
    serve::TileServer server(tileset, terrain, opt);
    server.bind();
    std::printf("listening on %s\n", server.url().c_str());
    std::printf("world %s, root level %d (%" PRId64 " tiles across, levels 0..%d), %d generation threads, queue %zu%s%s\n",
                hash_hex(params_hash(params)).c_str(), root_level, int64_t{1} << root_level, root_level - 1, opt.source.threads,
                opt.source.queue_capacity, opt.source.cache_path.empty() ? "" : (", cache " + opt.source.cache_path).c_str(),
                server.web_files() ? "" : ", no web viewer (see --web-root)");
    std::fflush(stdout);

    std::atomic<bool> done{false};
    std::atomic<int> received{0};
    std::thread watcher([&] {
        // pthread_kill from the main thread below ends the wait when run() returns by itself.
        int signal_number = 0;
        sigwait(&stop_signals, &signal_number);
        if (!done.load()) received = signal_number;
        // stop() before run() has started listening would be lost: repeat until it returns.
        while (!done.load()) {
            server.stop();
            std::this_thread::sleep_for(std::chrono::milliseconds(20));
        }
    });
    server.run();
    done = true;
    if (received.load() == 0) pthread_kill(watcher.native_handle(), SIGTERM);
    watcher.join();

    const serve::ServerStats s = server.stats();
    const serve::TileSourceStats t = server.source_stats();
    std::printf("stopped%s: %" PRIu64 " requests, %" PRIu64 " tiles (%" PRIu64 " from memory, %" PRIu64 " from the cache, %" PRIu64
                " generated, %" PRIu64 " written back), %" PRIu64 " subtrees, %" PRIu64 " not modified, %" PRIu64 " refused, %" PRIu64
                " busy, %" PRIu64 " failed\n",
                received == SIGINT ? " (SIGINT)" : received == SIGTERM ? " (SIGTERM)" : "", s.requests, s.tiles, t.from_memory,
                t.from_cache, t.generated, t.written_back, s.subtrees, s.not_modified, s.refused, s.busy, s.failed);
    return 0;
}

} // namespace patchwork::cli
