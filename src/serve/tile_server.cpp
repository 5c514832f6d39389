#include "serve/tile_server.hpp"

#include "serve/request_path.hpp"

#include "patchwork/error.hpp"
#include "patchwork/hash.hpp"

#include <httplib.h>

#include <sys/socket.h>

#include <atomic>
#include <chrono>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <thread>

namespace patchwork::serve {

namespace {

// The web root is read once, at start: at most this much, so a wrong --web-root (a home
// directory, say) is refused rather than read into memory.
constexpr uint64_t kMaxWebBytes = 64u << 20;
constexpr size_t kMaxWebFiles = 4096;
// Connections waiting to be accepted, at most (the kernel caps it at net.core.somaxconn).
constexpr int kListenBacklog = 1024;

const char* content_type(const std::filesystem::path& p) {
    const std::string ext = p.extension().string();
    if (ext == ".html") return "text/html; charset=utf-8";
    if (ext == ".js" || ext == ".mjs") return "text/javascript; charset=utf-8";
    if (ext == ".css") return "text/css; charset=utf-8";
    if (ext == ".json") return "application/json";
    if (ext == ".png") return "image/png";
    if (ext == ".svg") return "image/svg+xml";
    if (ext == ".wasm") return "application/wasm";
    if (ext == ".glb") return "model/gltf-binary";
    return "application/octet-stream";
}

std::string etag_of(const void* data, size_t size) { return "\"" + hash_hex(hash_bytes(data, size)) + "\""; }

void refuse(httplib::Response& res, int status, const std::string& reason) {
    res.status = status;
    res.set_content(reason + "\n", "text/plain; charset=utf-8");
}

// If-None-Match naming `etag` (or *): the client's copy is current.
bool not_modified(const httplib::Request& req, const std::string& etag) {
    if (!req.has_header("If-None-Match")) return false;
    const std::string v = req.get_header_value("If-None-Match");
    return v == "*" || v.find(etag) != std::string::npos;
}

TileSourceOptions with_content_options(TileSourceOptions o, const ImplicitTileset& tileset) {
    o.content_options = [&tileset](int level) { return tileset.content_options(level); };
    return o;
}

} // namespace

struct TileServer::Counters {
    std::atomic<uint64_t> requests{0}, tiles{0}, subtrees{0}, not_modified{0}, refused{0}, busy{0}, failed{0};
};

TileServer::TileServer(const ImplicitTileset& tileset, const Terrain& terrain, const ServerOptions& options)
    : tileset_(tileset), options_(options), source_(terrain, with_content_options(options.source, tileset)),
      http_(std::make_unique<httplib::Server>()),
      counters_(std::make_unique<Counters>()) {
    if (!options_.web_root.empty()) load_web_root(options_.web_root);
    tileset_json_ = tileset_.tileset_json();
    tileset_etag_ = etag_of(tileset_json_.data(), tileset_json_.size());

    httplib::Server& s = *http_;
    const int threads = std::max(1, options_.connections);
    s.new_task_queue = [threads] { return new httplib::ThreadPool(static_cast<size_t>(threads)); };
    s.set_keep_alive_max_count(1000);
    // An answer goes out as two writes (headers, then body); with Nagle's algorithm on, the
    // second waits for the client's delayed ACK: 40 ms added to every request on Linux.
    s.set_tcp_nodelay(true);
    // cpp-httplib's default sets SO_REUSEPORT, which lets a second server bind a port that one is
    // already serving (and the kernel split the traffic between them): SO_REUSEADDR only, so a
    // busy port is an error and a restart still binds at once. The socket is kept to widen its
    // listen backlog after bind (bind()).
    s.set_socket_options([this](socket_t sock) {
        const int yes = 1;
        ::setsockopt(sock, SOL_SOCKET, SO_REUSEADDR, &yes, sizeof yes);
        listen_socket_ = sock;
    });
    s.set_payload_max_length(64 * 1024);  // requests carry no body worth having
    s.set_error_handler([](const httplib::Request&, httplib::Response& res) {
        if (res.body.empty()) res.set_content("HTTP " + std::to_string(res.status) + "\n", "text/plain");
    });

    // One handler for every method and path, so no route is left to a default.
    s.set_pre_routing_handler([this](const httplib::Request& req, httplib::Response& res) {
        ++counters_->requests;
        res.set_header("Access-Control-Allow-Origin", "*");
        if (req.method == "OPTIONS") {
            res.status = 204;
            res.set_header("Access-Control-Allow-Methods", "GET, HEAD, OPTIONS");
            res.set_header("Access-Control-Allow-Headers", "If-None-Match, Range");
            return httplib::Server::HandlerResponse::Handled;
        }
        // A request whose framing is ambiguous is refused and its connection closed (RFC 9112
        // §6.3): behind a proxy that reads the length another way it could smuggle a request.
        if (req.has_header("Content-Length")) {
            const std::string v = req.get_header_value("Content-Length");
            const bool plain = req.get_header_value_count("Content-Length") == 1 && !v.empty() && v.size() <= 18 &&
                               v.find_first_not_of("0123456789") == std::string::npos;
            if (!plain) {
                ++counters_->refused;
                res.set_header("Connection", "close");
                refuse(res, 400, "malformed Content-Length");
                return httplib::Server::HandlerResponse::Handled;
            }
        }
        if (req.method != "GET" && req.method != "HEAD") {
            ++counters_->refused;
            res.set_header("Allow", "GET, HEAD, OPTIONS");
            refuse(res, 405, req.method + " is not served: this server only answers GET and HEAD");
            return httplib::Server::HandlerResponse::Handled;
        }
        std::string_view target = req.target;
        if (const size_t q = target.find('?'); q != std::string_view::npos) target = target.substr(0, q);
        const Route route = route_request(target, req.path, tileset_);
        switch (route.kind) {
        case RouteKind::Refused:
            ++counters_->refused;
            refuse(res, route.status, route.reason);
            break;
        case RouteKind::Tileset:
            res.set_header("Cache-Control", "no-cache");
            res.set_header("ETag", tileset_etag_);
            if (not_modified(req, tileset_etag_)) res.status = 304;
            else res.set_content(tileset_json_, "application/json");
            break;
        case RouteKind::Subtree: {
            ++counters_->subtrees;
            const std::vector<uint8_t> bytes = tileset_.subtree_file(route.tile);
            const std::string etag = etag_of(bytes.data(), bytes.size());
            res.set_header("Cache-Control", "public, max-age=31536000, immutable");
            res.set_header("ETag", etag);
            if (not_modified(req, etag)) res.status = 304;
            else res.set_content(reinterpret_cast<const char*>(bytes.data()), bytes.size(), "application/octet-stream");
            break;
        }
        case RouteKind::Tile: {
            ++counters_->tiles;
            try {
                const std::optional<ContentPtr> c = source_.get(tileset_.world_key(route.tile));
                if (!c) {
                    ++counters_->busy;
                    res.set_header("Retry-After", "1");
                    refuse(res, 503, "the generation queue is full (" + std::to_string(options_.source.queue_capacity) +
                                         " tiles waiting); retry shortly");
                    break;
                }
                const TileContent& t = **c;
                res.set_header("Cache-Control", "public, max-age=31536000, immutable");
                res.set_header("ETag", t.etag);
                if (not_modified(req, t.etag)) {
                    ++counters_->not_modified;
                    res.status = 304;
                } else {
                    // Sent straight from the shared content: no copy per request.
                    const ContentPtr keep = *c;
                    res.set_content_provider(t.glb.size(), "model/gltf-binary",
                                             [keep](size_t offset, size_t length, httplib::DataSink& sink) {
                                                 return sink.write(reinterpret_cast<const char*>(keep->glb.data()) + offset, length);
                                             });
                }
            } catch (const std::exception& e) {
                ++counters_->failed;
                refuse(res, 500, std::string("could not build ") + describe(tileset_, route.tile) + ": " + e.what());
            }
            break;
        }
        case RouteKind::WebFile: {
            const auto it = web_.find(route.file);
            if (it == web_.end()) {
                ++counters_->refused;
                refuse(res, 404, web_.empty() ? "no such file (this server has no web viewer: see --web-root)" : "no such file");
                break;
            }
            res.set_header("Cache-Control", "no-cache");
            res.set_header("ETag", it->second.etag);
            if (not_modified(req, it->second.etag)) res.status = 304;
            else res.set_content(it->second.bytes, it->second.type.c_str());
            break;
        }
        }
        return httplib::Server::HandlerResponse::Handled;
    });
}

TileServer::~TileServer() = default;

void TileServer::load_web_root(const std::string& dir) {
    namespace fs = std::filesystem;
    std::error_code ec;
    if (!fs::is_directory(dir, ec)) throw Error("--web-root '" + dir + "' is not a directory");
    uint64_t total = 0;
    for (auto it = fs::recursive_directory_iterator(dir, ec); !ec && it != fs::recursive_directory_iterator(); it.increment(ec)) {
        if (!it->is_regular_file(ec)) continue;
        const fs::path rel = fs::relative(it->path(), dir, ec);
        const std::string name = rel.generic_string();
        // Only names the router can ask for are loaded (request_path.hpp's characters).
        if (name.find_first_not_of("abcdefghijklmnopqrstuvwxyzABCDEFGHIJKLMNOPQRSTUVWXYZ0123456789._/-") != std::string::npos) continue;
        total += it->file_size(ec);
        if (total > kMaxWebBytes || web_.size() >= kMaxWebFiles)
            throw Error("--web-root '" + dir + "' holds more than " + std::to_string(kMaxWebBytes >> 20) + " MiB or " +
                        std::to_string(kMaxWebFiles) + " files: is it the web viewer's directory?");
        std::ifstream in(it->path(), std::ios::binary);
        std::ostringstream bytes;
        bytes << in.rdbuf();
        if (!in) throw Error("cannot read '" + it->path().string() + "'");
        WebFile f;
        f.bytes = std::move(bytes).str();
        f.type = content_type(it->path());
        f.etag = etag_of(f.bytes.data(), f.bytes.size());
        web_.emplace(name, std::move(f));
    }
    if (ec) throw Error("cannot list --web-root '" + dir + "': " + ec.message());
}

int TileServer::bind() {
    const int port = options_.port == 0 ? http_->bind_to_any_port(options_.bind.c_str())
                                        : (http_->bind_to_port(options_.bind.c_str(), options_.port) ? options_.port : -1);
    if (port <= 0)
        throw Error("cannot listen on " + options_.bind + ":" + std::to_string(options_.port) +
                    " (address in use, not this machine's, or a privileged port)");
    // cpp-httplib listens with a backlog of 5: 64 clients connecting at once overflow it, and
    // the kernel drops their SYNs, which are resent a second later. listen() again on the
    // listening socket sets a larger backlog (Linux and the BSDs allow it).
    if (listen_socket_ >= 0) ::listen(listen_socket_, kListenBacklog);
    port_ = port;
    return port;
}

std::string TileServer::url() const {
    const std::string host = options_.bind.find(':') != std::string::npos ? "[" + options_.bind + "]" : options_.bind;
    return "http://" + host + ":" + std::to_string(port_) + "/";
}

void TileServer::run() {
    run_entered_ = true;
    if (!stop_requested_) http_->listen_after_bind();
    run_finished_ = true;
    source_.stop();
}

void TileServer::stop() {
    stop_requested_ = true;
    // run() may be between its check of stop_requested_ and the start of httplib's listen loop:
    // wait until that loop runs (then httplib's stop() ends it) or run() has returned.
    while (run_entered_ && !run_finished_ && !http_->is_running()) std::this_thread::sleep_for(std::chrono::milliseconds(1));
    http_->stop();
}

ServerStats TileServer::stats() const {
    const Counters& c = *counters_;
    return {c.requests.load(), c.tiles.load(), c.subtrees.load(), c.not_modified.load(), c.refused.load(), c.busy.load(), c.failed.load()};
}

} // namespace patchwork::serve
