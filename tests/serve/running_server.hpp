// For the server's tests: a TileServer on a free loopback port, run on a thread for the test's
// life, and a raw TCP connection to it that sends and reads bytes as a slow, idle or pipelining
// client would (cpp-httplib's client is the polite one).
#pragma once

#include "serve/tile_server.hpp"
#include "tiles3d/implicit_tileset.hpp"

#include "patchwork/terrain.hpp"
#include "patchwork/world_params.hpp"

#include <optional>
#include <string>
#include <thread>

namespace patchwork::test {

/// Default test options: port 0, two generation threads.
serve::ServerOptions server_options();

struct RunningServer {
    Terrain terrain;
    ImplicitTileset tileset;
    serve::TileServer server;
    std::thread thread;
    int port = 0;
    /// A tileset of root level `root_level`, the whole root or `coverage`.
    RunningServer(const WorldParams& p, const serve::ServerOptions& o, int root_level = 6,
                  const std::optional<TilesetCoverage>& coverage = std::nullopt);
    /// stop(), then joins the thread.
    ~RunningServer();
    /// The URL path of implicit tile (depth, x, y)'s content, and of a subtree file.
    std::string tile(int depth, uint64_t x, uint64_t y, TileCompression c = TileCompression::Meshopt) const {
        return "/" + tileset.content_path({depth, x, y}, c);
    }
    std::string subtree(int depth, uint64_t x, uint64_t y) const { return "/" + tileset.subtree_path({depth, x, y}); }
    RunningServer(const RunningServer&) = delete;
    RunningServer& operator=(const RunningServer&) = delete;
};

/// One TCP connection to 127.0.0.1:port. Throws std::runtime_error when it cannot connect.
class RawConnection {
public:
    explicit RawConnection(int port);
    ~RawConnection();
    RawConnection(const RawConnection&) = delete;
    RawConnection& operator=(const RawConnection&) = delete;

    void send(const std::string& bytes);
    /// Whatever arrives within `seconds` or until the server closes, whichever is first.
    std::string read_for(double seconds);
    /// One whole response (head and Content-Length of body; no body for a 304), waiting up to
    /// `seconds` for it; empty when it does not come in time or the connection ends first.
    std::string read_response(double seconds, bool head_only = false);
    /// Whether the server closes the connection within `seconds` (bytes before the close are
    /// read and dropped).
    bool closed_within(double seconds);

private:
    int fd_ = -1;
    std::string pending_;  // read past the last response
};

/// The status code of a response read by read_response (0 for none).
int status_of(const std::string& response);
/// A header's value in a response, or empty.
std::string header_of(const std::string& response, const std::string& name);
/// The body of a response.
std::string body_of(const std::string& response);

/// How many threads this process has now (/proc/self/status).
int thread_count();

} // namespace patchwork::test
