// patchwork serve: the world as a live 3D Tiles 1.1 source and a web viewer (src/serve).
#include "cli_args.hpp"
#include "commands.hpp"

#include "../serve/tile_server.hpp"

#include "patchwork/implicit_tileset.hpp"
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
    const Args args("serve", argv, {{"cache"}, {"bind"}, {"port"}, {"threads"}, {"root-level"}, {"queue"}, {"connections"},
                                    {"memory-mb"}, {"web-root"}});
    serve::ServerOptions opt;
    opt.bind = args.get("bind").value_or("127.0.0.1");
    opt.port = static_cast<int>(args.get_int("port", 0, 65535).value_or(8080));
    opt.connections = static_cast<int>(args.get_int("connections", 1, 4096).value_or(128));
    opt.source.threads = static_cast<int>(args.get_int("threads", 1, 1024).value_or(std::max(1u, std::thread::hardware_concurrency())));
    opt.source.queue_capacity = static_cast<size_t>(args.get_int("queue", 1, 1 << 20).value_or(128));
    opt.source.memory_bytes = static_cast<size_t>(args.get_int("memory-mb", 0, 1 << 20).value_or(256)) << 20;
    opt.source.cache_path = args.get("cache").value_or("");
    opt.web_root = args.get("web-root").value_or(PATCHWORK_WEB_DIR);
    const int root_level = static_cast<int>(
        args.get_int("root-level", ImplicitTileset::kMinRootLevel, ImplicitTileset::kMaxRootLevel).value_or(ImplicitTileset::kDefaultRootLevel));
    const WorldParams params = args.world();
    if (!args.has("web-root") && !opt.web_root.empty() && !std::filesystem::is_directory(opt.web_root)) opt.web_root.clear();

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
