#include "serve/tile_server.hpp"

#include "serve/request_path.hpp"
#include "tiles3d/gzip.hpp"

#include "patchwork/error.hpp"

#include <algorithm>
#include <charconv>
#include <chrono>
#include <filesystem>
#include <fstream>
#include <sstream>

namespace patchwork::serve {

namespace {

// The web root is read once, at start: at most this much, so a wrong --web-root (a home
// directory, say) is refused rather than read into memory.
constexpr uint64_t kMaxWebBytes = 64u << 20;
constexpr size_t kMaxWebFiles = 4096;
constexpr const char* kImmutable = "public, max-age=31536000, immutable";
constexpr const char* kAllow = "GET, HEAD, OPTIONS";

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

// Whether an Accept-Encoding header admits gzip: a "gzip" or "*" coding whose q is not 0.
bool accepts_gzip(std::string_view header) {
    const auto trim = [](std::string_view v) {
        while (!v.empty() && (v.front() == ' ' || v.front() == '\t')) v.remove_prefix(1);
        while (!v.empty() && (v.back() == ' ' || v.back() == '\t')) v.remove_suffix(1);
        return v;
    };
    size_t start = 0;
    while (start < header.size()) {
        const size_t end = std::min(header.find(',', start), header.size());
        const std::string_view item = header.substr(start, end - start);
        start = end + 1;
        const size_t semi = item.find(';');
        const std::string_view coding = trim(item.substr(0, semi));
        if (coding != "gzip" && coding != "*") continue;
        if (semi == std::string_view::npos) return true;
        const std::string_view param = trim(item.substr(semi + 1));
        if (param.substr(0, 2) != "q=") return true;
        double q = 1.0;
        const std::string_view v = trim(param.substr(2));
        const auto [ptr, ec] = std::from_chars(v.data(), v.data() + v.size(), q);
        if (ec != std::errc() || q > 0.0) return true;
    }
    return false;
}

// If-None-Match naming `etag` (or *): the client's copy is current.
bool not_modified(const HttpRequest& req, const std::string& etag) {
    const std::string_view v = req.header("If-None-Match");
    return !v.empty() && (v == "*" || v.find(etag) != std::string_view::npos);
}

TileSourceOptions with_content_options(TileSourceOptions o, const ImplicitTileset& tileset) {
    o.content_options = [&tileset](int level, TileCompression c) { return tileset.content_options(level, c); };
    return o;
}

// An answer whose body is shared bytes.
HttpResponse shared_body(std::shared_ptr<const void> owner, const void* data, size_t size, const char* type) {
    HttpResponse r;
    r.body_owner = std::move(owner);
    r.body_data = static_cast<const uint8_t*>(data);
    r.body_size = size;
    r.set("Content-Type", type);
    return r;
}

HttpResponse retry_later(int status, std::string reason) {
    HttpResponse r = HttpResponse::plain(status, std::move(reason));
    r.set("Retry-After", "1");
    return r;
}

} // namespace

struct TileServer::Counters {
    std::atomic<uint64_t> requests{0}, tiles{0}, subtrees{0}, not_modified{0}, refused{0}, busy{0}, too_many{0}, missing{0}, failed{0};
    std::array<std::atomic<uint64_t>, 600> by_status{};  // answers by status code
};

TileServer::TileServer(const ImplicitTileset& tileset, const Terrain& terrain, const ServerOptions& options)
    : tileset_(tileset), options_(options), source_(terrain, with_content_options(options.source, tileset)),
      listener_(
          options.network, [this](const HttpRequest& r, const std::string& peer, Respond respond) { handle(r, peer, std::move(respond)); },
          [this](const std::string& peer, int status) { count_refusal(peer, status); }),
      counters_(std::make_unique<Counters>()) {
    if (!options_.web_root.empty()) load_web_root(options_.web_root);
    if (!options_.access_log.empty()) log_ = std::make_unique<AccessLog>(options_.access_log);
    const std::string json = tileset_.tileset_json();
    tileset_json_ = encode(std::vector<uint8_t>(json.begin(), json.end()));
}

TileServer::~TileServer() = default;

std::string TileServer::client_of(const HttpRequest& req, const std::string& peer) const {
    if (std::find(options_.trusted_proxies.begin(), options_.trusted_proxies.end(), peer) == options_.trusted_proxies.end()) return peer;
    // The proxy appends the address it saw to X-Forwarded-For: the last entry is the one it vouches for.
    std::string_view xff = req.header("X-Forwarded-For");
    if (const size_t comma = xff.rfind(','); comma != std::string_view::npos) xff.remove_prefix(comma + 1);
    while (!xff.empty() && xff.front() == ' ') xff.remove_prefix(1);
    while (!xff.empty() && xff.back() == ' ') xff.remove_suffix(1);
    const bool address = !xff.empty() && xff.size() <= 45 && xff.find_first_not_of("0123456789abcdefABCDEF:.") == std::string_view::npos;
    return address ? std::string(xff) : peer;
}

void TileServer::handle(const HttpRequest& req, const std::string& peer, Respond respond) {
    ++counters_->requests;
    const auto start = std::chrono::steady_clock::now();
    const std::string client = client_of(req, peer);
    // Every answer: CORS, counted by status, logged.
    Respond finish = [this, start, client, method = req.method, target = req.target, respond = std::move(respond)](HttpResponse r) {
        r.set("Access-Control-Allow-Origin", "*");
        if (r.status >= 0 && r.status < static_cast<int>(counters_->by_status.size())) ++counters_->by_status[static_cast<size_t>(r.status)];
        if (log_) {
            const bool body = method != "HEAD" && r.status != 204 && r.status != 304;
            const double ms = std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - start).count();
            log_->write(client, method, target, r.status, body ? r.size() : 0, ms);
        }
        respond(std::move(r));
    };
    if (req.method == "OPTIONS") {
        HttpResponse r;
        r.status = 204;
        r.set("Access-Control-Allow-Methods", kAllow);
        r.set("Access-Control-Allow-Headers", "If-None-Match, Range");
        return finish(std::move(r));
    }
    if (req.method != "GET" && req.method != "HEAD") {
        ++counters_->refused;
        HttpResponse r = HttpResponse::plain(405, req.method + " is not served: this server only answers GET and HEAD");
        r.set("Allow", kAllow);
        return finish(std::move(r));
    }
    std::string_view path = req.target;
    if (const size_t q = path.find('?'); q != std::string_view::npos) path = path.substr(0, q);
    std::optional<Route> tile;
    HttpResponse r = answer_static(req, path, tile);
    if (!tile) return finish(std::move(r));
    answer_tile(req, tile->tile, tile->compression, client, std::move(finish));
}

// A request the connection refused before it had a head (framing, limits, deadline): counted by
// status and logged with "-" for its method and path, which are unknown or not to be trusted.
void TileServer::count_refusal(const std::string& peer, int status) {
    ++counters_->requests;
    ++counters_->refused;
    if (status >= 0 && status < static_cast<int>(counters_->by_status.size())) ++counters_->by_status[static_cast<size_t>(status)];
    if (log_) log_->write(peer, "-", "-", status, 0, 0.0);
}

// Everything but a tile's content: answered at once, on the event loop.
HttpResponse TileServer::answer_static(const HttpRequest& req, std::string_view path, std::optional<Route>& tile) {
    if (path == "/healthz") return HttpResponse::plain(200, "ok");
    if (path == "/metrics") {
        HttpResponse r;
        r.text = metrics_text();
        r.set("Content-Type", "text/plain; version=0.0.4; charset=utf-8");
        r.set("Cache-Control", "no-store");
        return r;
    }
    const std::string decoded = percent_decoded(path);
    const Route route = route_request(path, decoded, tileset_);
    switch (route.kind) {
    case RouteKind::Refused:
        ++counters_->refused;
        return HttpResponse::plain(route.status, route.reason);
    case RouteKind::Tileset: return answer_encoded(req, tileset_json_, "application/json", "no-cache");
    case RouteKind::Subtree:
        ++counters_->subtrees;
        return answer_encoded(req, subtree(route.tile), "application/octet-stream", kImmutable);
    case RouteKind::Tile:
        tile = route;
        return {};
    case RouteKind::WebFile: {
        const auto it = web_.find(route.file);
        if (it == web_.end()) {
            ++counters_->refused;
            return HttpResponse::plain(404, web_.empty() ? "no such file (this server has no web viewer: see --web-root)" : "no such file");
        }
        const WebFile& f = *it->second;
        HttpResponse r;
        if (not_modified(req, f.etag)) r.status = 304;
        else r = shared_body(it->second, f.bytes.data(), f.bytes.size(), f.type.c_str());
        r.set("Cache-Control", "no-cache");
        r.set("ETag", f.etag);
        return r;
    }
    }
    return HttpResponse::plain(500, "unrouted request");
}

std::shared_ptr<const TileServer::Encoded> TileServer::encode(std::vector<uint8_t> bytes) {
    auto e = std::make_shared<Encoded>();
    e->gzip = gzip_compressed(bytes);
    e->identity = std::move(bytes);
    e->identity_etag = entity_tag(e->identity.data(), e->identity.size());
    e->gzip_etag = entity_tag(e->gzip.data(), e->gzip.size());
    return e;
}

// The gzipped bytes for a client that accepts them, else the bytes as they are; either way
// Vary: Accept-Encoding, and each with its own ETag (they are different bytes).
HttpResponse TileServer::answer_encoded(const HttpRequest& req, const std::shared_ptr<const Encoded>& file, const char* type,
                                        const char* cache_control) const {
    const bool gz = accepts_gzip(req.header("Accept-Encoding"));
    const std::vector<uint8_t>& bytes = gz ? file->gzip : file->identity;
    const std::string& etag = gz ? file->gzip_etag : file->identity_etag;
    HttpResponse r;
    if (not_modified(req, etag)) r.status = 304;
    else r = shared_body(file, bytes.data(), bytes.size(), type);
    if (gz) r.set("Content-Encoding", "gzip");
    r.set("Vary", "Accept-Encoding");
    r.set("Cache-Control", cache_control);
    r.set("ETag", etag);
    return r;
}

// Subtree files are made once each: for a whole-world server every one is the same few bytes.
std::shared_ptr<const TileServer::Encoded> TileServer::subtree(ImplicitTile root) {
    constexpr size_t kKept = 4096;
    {
        std::lock_guard lock(subtrees_mutex_);
        if (const auto it = subtrees_.find(root); it != subtrees_.end()) return it->second;
    }
    std::shared_ptr<const Encoded> e = encode(tileset_.subtree_file(root));
    std::lock_guard lock(subtrees_mutex_);
    if (subtrees_.size() >= kKept) subtrees_.clear();
    subtrees_.emplace(root, e);
    return e;
}

void TileServer::answer_tile(const HttpRequest& req, ImplicitTile t, TileCompression compression, const std::string& client, Respond respond) {
    ++counters_->tiles;
    const std::string if_none_match(req.header("If-None-Match"));
    const bool gzip = accepts_gzip(req.header("Accept-Encoding"));
    const std::string what = describe(tileset_, t);
    const size_t queue = options_.source.queue_capacity, per_client = options_.source.builds_per_client;
    source_.get({tileset_.world_key(t), compression}, client, [this, if_none_match, gzip, what, queue, per_client, respond = std::move(respond)](TileResult res) {
        switch (res.outcome) {
        case TileOutcome::Busy:
            ++counters_->busy;
            return respond(retry_later(503, "the generation queue is full (" + std::to_string(queue) + " tiles waiting); retry shortly"));
        case TileOutcome::TooMany:
            ++counters_->too_many;
            return respond(retry_later(429, "this client has " + std::to_string(per_client) + " tiles being built; retry shortly"));
        case TileOutcome::Missing:
            ++counters_->missing;
            return respond(HttpResponse::plain(404, what + " is not in the cache, and this server serves only what the cache holds"));
        case TileOutcome::Failed:
            ++counters_->failed;
            return respond(HttpResponse::plain(500, "could not build " + what + ": " + res.error));
        case TileOutcome::Ready: break;
        }
        const TileContent& c = *res.content;
        // The gzipped bytes once the background has made them, for a client that takes gzip.
        const bool gz = gzip && !c.gzip.empty();
        const std::vector<uint8_t>& bytes = gz ? c.gzip : c.glb;
        const std::string& etag = gz ? c.gzip_etag : c.etag;
        const bool current = !if_none_match.empty() && (if_none_match == "*" || if_none_match.find(etag) != std::string::npos);
        HttpResponse r;
        if (current) {
            ++counters_->not_modified;
            r.status = 304;
        } else {
            // Sent straight from the shared content: no copy per request.
            r = shared_body(res.content, bytes.data(), bytes.size(), "model/gltf-binary");
        }
        if (gz) r.set("Content-Encoding", "gzip");
        r.set("Vary", "Accept-Encoding");
        r.set("Cache-Control", kImmutable);
        r.set("ETag", etag);
        respond(std::move(r));
    });
}

std::string TileServer::metrics_text() const {
    std::ostringstream m;
    const auto metric = [&](const char* name, const char* type, const char* help) {
        m << "# HELP " << name << ' ' << help << "\n# TYPE " << name << ' ' << type << '\n';
    };
    metric("patchwork_http_requests_total", "counter", "Requests answered, by status.");
    for (size_t s = 0; s < counters_->by_status.size(); ++s)
        if (const uint64_t n = counters_->by_status[s].load()) m << "patchwork_http_requests_total{status=\"" << s << "\"} " << n << '\n';
    const TileSourceStats t = source_.stats();
    metric("patchwork_tiles_served_total", "counter", "Tile contents answered, by where they came from.");
    m << "patchwork_tiles_served_total{source=\"memory\"} " << t.from_memory << '\n'
      << "patchwork_tiles_served_total{source=\"cache\"} " << t.from_cache << '\n'
      << "patchwork_tiles_served_total{source=\"built\"} " << t.generated << '\n';
    metric("patchwork_tiles_built_total", "counter", "Tiles built on request.");
    m << "patchwork_tiles_built_total " << t.generated << '\n';
    metric("patchwork_tile_requests_refused_total", "counter", "Tile requests not answered with content, by reason.");
    m << "patchwork_tile_requests_refused_total{reason=\"queue_full\"} " << t.busy << '\n'
      << "patchwork_tile_requests_refused_total{reason=\"client_limit\"} " << t.too_many << '\n'
      << "patchwork_tile_requests_refused_total{reason=\"not_in_cache\"} " << t.missing << '\n'
      << "patchwork_tile_requests_refused_total{reason=\"failed\"} " << t.failed << '\n';
    metric("patchwork_tiles_written_back_total", "counter", "Built tiles written to the cache file.");
    m << "patchwork_tiles_written_back_total " << t.written_back << '\n';
    metric("patchwork_cache_rows_not_written_total", "counter", "Rows the cache file refused (a full disk); their tiles were served anyway.");
    m << "patchwork_cache_rows_not_written_total " << t.not_written_back << '\n';
    metric("patchwork_generation_queue_depth", "gauge", "Tiles waiting to be read from the cache or built.");
    m << "patchwork_generation_queue_depth " << t.queued << '\n';
    metric("patchwork_open_connections", "gauge", "Connections open now.");
    m << "patchwork_open_connections " << listener_.open_connections() << '\n';
    metric("patchwork_connections_accepted_total", "counter", "Connections accepted since the start.");
    m << "patchwork_connections_accepted_total " << listener_.accepted() << '\n';
    metric("patchwork_tile_build_seconds", "histogram", "Time to build a tile and make its GLB.");
    uint64_t cumulative = 0;
    for (size_t b = 0; b < kBuildSecondsBuckets.size(); ++b) {
        cumulative += t.build_buckets[b];
        m << "patchwork_tile_build_seconds_bucket{le=\"" << kBuildSecondsBuckets[b] << "\"} " << cumulative << '\n';
    }
    cumulative += t.build_buckets.back();
    m << "patchwork_tile_build_seconds_bucket{le=\"+Inf\"} " << cumulative << '\n'
      << "patchwork_tile_build_seconds_sum " << t.build_seconds << '\n'
      << "patchwork_tile_build_seconds_count " << cumulative << '\n';
    return m.str();
}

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
        auto f = std::make_shared<WebFile>();
        f->bytes = std::move(bytes).str();
        f->type = content_type(it->path());
        f->etag = entity_tag(f->bytes.data(), f->bytes.size());
        web_.emplace(name, std::move(f));
    }
    if (ec) throw Error("cannot list --web-root '" + dir + "': " + ec.message());
}

int TileServer::bind() {
    port_ = listener_.bind();
    return port_;
}

std::string TileServer::url() const {
    const std::string& b = options_.network.bind;
    const std::string host = b.find(':') != std::string::npos ? "[" + b + "]" : b;
    return "http://" + host + ":" + std::to_string(port_) + "/";
}

void TileServer::run() {
    listener_.run();
    source_.stop();
}

void TileServer::stop() { listener_.stop(); }

ServerStats TileServer::stats() const {
    const Counters& c = *counters_;
    return {c.requests.load(), c.tiles.load(), c.subtrees.load(), c.not_modified.load(), c.refused.load(), c.busy.load(),
            c.too_many.load(), c.missing.load(), c.failed.load()};
}

} // namespace patchwork::serve
