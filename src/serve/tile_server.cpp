#include "serve/tile_server.hpp"

#include "patchwork/error.hpp"

#include <algorithm>
#include <chrono>
#include <sstream>

namespace patchwork::serve {

namespace {

TileSourceOptions with_content_options(TileSourceOptions o, const ImplicitTileset& tileset) {
    o.content_options = [&tileset](int level, TileCompression c) { return tileset.content_options(level, c); };
    return o;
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
      counters_(std::make_unique<Counters>()), answers_(tileset, options.web_root, [this] { return metrics_text(); }) {
    if (!options_.access_log.empty()) log_ = std::make_unique<AccessLog>(options_.access_log);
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
    StaticAnswers::Answer a = answers_.answer(req);
    if (a.refused) ++counters_->refused;
    if (a.subtree) ++counters_->subtrees;
    if (!a.tile) return finish(std::move(a.response));
    answer_tile(req, a.tile->tile, a.tile->compression, client, std::move(finish));
}

// A request the connection refused before it had a head (framing, limits, deadline): counted by
// status and logged with "-" for its method and path, which are unknown or not to be trusted.
void TileServer::count_refusal(const std::string& peer, int status) {
    ++counters_->requests;
    ++counters_->refused;
    if (status >= 0 && status < static_cast<int>(counters_->by_status.size())) ++counters_->by_status[static_cast<size_t>(status)];
    if (log_) log_->write(peer, "-", "-", status, 0, 0.0);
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
