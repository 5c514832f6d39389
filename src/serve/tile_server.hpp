// TileServer: `patchwork serve`. Routes (request_path.hpp):
//   GET /tileset.json, /subtrees/{level}/{x}/{y}.subtree, /tiles/{level}/{x}/{y}.glb, the web
//   viewer's files (/ is index.html), and for operators /healthz and /metrics (Prometheus).
// Connections are events, not threads (http_listener.hpp): deadlines and a cap keep slow, idle or
// hostile clients from holding the server. Tile builds run on the TileSource's workers behind its
// bounded queue (503 with Retry-After past it) and a per-client cap (429 with Retry-After). Tiles
// and subtrees never change for a world, so they carry an ETag and a year-long immutable
// Cache-Control; tileset.json is revalidated (no-cache), since the same address may serve another
// world tomorrow. Every answer allows any origin (CORS), so a viewer on another site can stream
// the world.
#pragma once

#include "serve/access_log.hpp"
#include "serve/http_listener.hpp"
#include "serve/http_message.hpp"
#include "serve/request_path.hpp"
#include "serve/static_answers.hpp"
#include "serve/tile_source.hpp"
#include "tiles3d/implicit_tileset.hpp"

#include <array>
#include <atomic>
#include <cstdint>
#include <map>
#include <memory>
#include <mutex>
#include <optional>
#include <string>
#include <vector>

namespace patchwork::serve {

struct ServerOptions {
    ListenerOptions network;            ///< address, port, connection cap, deadlines, limits
    std::string web_root;               ///< the web viewer's files, loaded at start; empty: none
    std::string access_log;             ///< one line a request: "-" stdout, a file path, empty none
    std::vector<std::string> trusted_proxies;  ///< peers whose X-Forwarded-For names the client
    TileSourceOptions source;
};

struct ServerStats {
    uint64_t requests = 0, tiles = 0, subtrees = 0, not_modified = 0, refused = 0, busy = 0, too_many = 0, missing = 0, failed = 0;
};

class TileServer {
public:
    /// Loads the web root (throws patchwork::Error naming a file it cannot read), opens the access
    /// log and the tile source (the cache, if any). `tileset` and `terrain` must outlive the server.
    TileServer(const ImplicitTileset& tileset, const Terrain& terrain, const ServerOptions& options);
    ~TileServer();

    /// Binds the address; returns the port (the chosen one for port 0). Throws patchwork::Error
    /// naming the address when it cannot bind.
    int bind();
    /// "http://ADDR:PORT/" once bound.
    std::string url() const;
    /// The open connections it holds at most (the cap, or the open-files limit's room).
    size_t capacity() const { return listener_.capacity(); }
    /// Serves until stop(); then finishes the tile source (builds in progress, write-back).
    void run();
    /// Drains (answers in progress go out) and makes run() return. Safe from any thread.
    void stop();

    /// Answers one request as the network would: the handler the listener calls (tests, the fuzz
    /// target). `respond` is called once, on this thread or a worker's.
    void handle(const HttpRequest& request, const std::string& peer, Respond respond);

    ServerStats stats() const;
    TileSourceStats source_stats() const { return source_.stats(); }
    size_t web_files() const { return answers_.web_files(); }
    /// The /metrics page: Prometheus text exposition format 0.0.4.
    std::string metrics_text() const;

private:
    std::string client_of(const HttpRequest& request, const std::string& peer) const;
    void count_refusal(const std::string& peer, int status);
    void answer_tile(const HttpRequest& request, ImplicitTile t, TileCompression compression, const std::string& client, Respond respond);

    const ImplicitTileset& tileset_;
    ServerOptions options_;
    TileSource source_;
    std::unique_ptr<AccessLog> log_;
    int port_ = 0;
    HttpListener listener_;
    struct Counters;
    std::unique_ptr<Counters> counters_;
    StaticAnswers answers_;  // after counters_: its /metrics reads them
};

} // namespace patchwork::serve
