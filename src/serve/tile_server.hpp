// TileServer: `patchwork serve` over HTTP/1.1 (cpp-httplib). Routes (request_path.hpp):
//   GET /tileset.json, /subtrees/{level}/{x}/{y}.subtree, /tiles/{level}/{x}/{y}.glb,
//   and the web viewer's files (/ is index.html).
// Connections are handled by a pool of `connections` threads (keep-alive; a connection holds
// its thread while open); tile builds run on the TileSource's workers, behind its bounded
// queue: past it the answer is 503 with Retry-After. Tiles and subtrees never change for a
// world, so they carry an ETag and a year-long immutable Cache-Control; tileset.json is
// revalidated (no-cache), since the same address may serve another world tomorrow. Every
// answer allows any origin (CORS), so a viewer on another site can stream the world.
#pragma once

#include "tiles3d/implicit_tileset.hpp"
#include "serve/tile_source.hpp"

#include <atomic>
#include <cstdint>
#include <map>
#include <memory>
#include <string>

namespace httplib {
class Server;
}

namespace patchwork::serve {

struct ServerOptions {
    std::string bind = "127.0.0.1";
    int port = 8080;             ///< 0: any free port
    int connections = 128;       ///< connection threads
    std::string web_root;        ///< the web viewer's files, loaded at start; empty: none
    TileSourceOptions source;
};

struct ServerStats {
    uint64_t requests = 0, tiles = 0, subtrees = 0, not_modified = 0, refused = 0, busy = 0, failed = 0;
};

class TileServer {
public:
    /// Loads the web root (throws patchwork::Error naming a file it cannot read) and opens the
    /// tile source (the cache, if any). `tileset` must outlive the server.
    TileServer(const ImplicitTileset& tileset, const Terrain& terrain, const ServerOptions& options);
    ~TileServer();

    /// Binds the address; returns the port (the chosen one for port 0). Throws patchwork::Error
    /// naming the address when it cannot bind.
    int bind();
    /// "http://ADDR:PORT/" once bound.
    std::string url() const;
    /// Serves until stop(); then finishes the tile source (builds in progress, write-back).
    void run();
    /// Makes run() return. Safe from any thread.
    void stop();

    ServerStats stats() const;
    TileSourceStats source_stats() const { return source_.stats(); }
    size_t web_files() const { return web_.size(); }

private:
    struct WebFile {
        std::string bytes, type, etag;
    };
    void load_web_root(const std::string& dir);

    const ImplicitTileset& tileset_;
    ServerOptions options_;
    TileSource source_;
    std::unique_ptr<httplib::Server> http_;
    std::map<std::string, WebFile> web_;
    std::string tileset_json_, tileset_etag_;
    int port_ = 0;
    int listen_socket_ = -1;
    // cpp-httplib's stop() does nothing until its listen loop has started, so a stop() that
    // comes right after run() was called (a short test, an early SIGTERM) would be lost and
    // run() would block in accept() for ever. run() and stop() meet through these instead.
    std::atomic<bool> stop_requested_{false}, run_entered_{false}, run_finished_{false};
    struct Counters;
    std::unique_ptr<Counters> counters_;
};

} // namespace patchwork::serve
