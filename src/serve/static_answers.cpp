#include "serve/static_answers.hpp"

#include "serve/ground_heights.hpp"
#include "tiles3d/gzip.hpp"

#include "patchwork/error.hpp"

#include <algorithm>
#include <charconv>
#include <filesystem>
#include <fstream>
#include <sstream>

namespace patchwork::serve {

namespace {

// The web root is read once, at start: at most this much, so a wrong --web-root (a home
// directory, say) is refused rather than read into memory.
constexpr uint64_t kMaxWebBytes = 64u << 20;
constexpr size_t kMaxWebFiles = 4096;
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

} // namespace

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

bool not_modified(const HttpRequest& req, const std::string& etag) {
    const std::string_view v = req.header("If-None-Match");
    return !v.empty() && (v == "*" || v.find(etag) != std::string_view::npos);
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

StaticAnswers::StaticAnswers(const ImplicitTileset& tileset, const std::string& web_root, std::function<std::string()> metrics)
    : tileset_(tileset), metrics_(std::move(metrics)) {
    if (!web_root.empty()) load_web_root(web_root);
    const std::string json = tileset_.tileset_json();
    tileset_json_ = encode(std::vector<uint8_t>(json.begin(), json.end()));
}

StaticAnswers::Answer StaticAnswers::answer(const HttpRequest& req) {
    Answer a;
    if (req.method == "OPTIONS") {
        a.response.status = 204;
        a.response.set("Access-Control-Allow-Methods", kAllow);
        a.response.set("Access-Control-Allow-Headers", "If-None-Match, Range");
        return a;
    }
    if (req.method != "GET" && req.method != "HEAD") {
        a.refused = true;
        // The method named, but no more of it than a method needs: the client's bytes are not echoed.
        const std::string method = req.method.size() > 32 ? req.method.substr(0, 32) + "…" : req.method;
        a.response = HttpResponse::plain(405, method + " is not served: this server only answers GET and HEAD");
        a.response.set("Allow", kAllow);
        return a;
    }
    std::string_view path = req.target, query;
    if (const size_t q = path.find('?'); q != std::string_view::npos) query = path.substr(q + 1), path = path.substr(0, q);

    if (path == "/healthz") {
        a.response = HttpResponse::plain(200, "ok");
        return a;
    }
    if (path == "/metrics") {
        a.response.text = metrics_ ? metrics_() : std::string();
        a.response.set("Content-Type", "text/plain; version=0.0.4; charset=utf-8");
        a.response.set("Cache-Control", "no-store");
        return a;
    }
    if (path == "/height") {
        a.response = ground_heights(tileset_.terrain(), query);
        a.refused = a.response.status != 200;
        return a;
    }
    const std::string decoded = percent_decoded(path);
    const Route route = route_request(path, decoded, tileset_);
    switch (route.kind) {
    case RouteKind::Refused:
        a.refused = true;
        a.response = HttpResponse::plain(route.status, route.reason);
        return a;
    case RouteKind::Tileset: a.response = answer_encoded(req, tileset_json_, "application/json", "no-cache"); return a;
    case RouteKind::Subtree:
        a.subtree = true;
        a.response = answer_encoded(req, subtree(route.tile), "application/octet-stream", kImmutable);
        return a;
    case RouteKind::Tile:
        a.tile = route;
        return a;
    case RouteKind::WebFile: {
        const auto it = web_.find(route.file);
        if (it == web_.end()) {
            a.refused = true;
            a.response = HttpResponse::plain(404, web_.empty() ? "no such file (this server has no web viewer: see --web-root)" : "no such file");
            return a;
        }
        const WebFile& f = *it->second;
        HttpResponse r;
        if (not_modified(req, f.etag)) r.status = 304;
        else r = shared_body(it->second, f.bytes.data(), f.bytes.size(), f.type.c_str());
        r.set("Cache-Control", "no-cache");
        r.set("ETag", f.etag);
        a.response = std::move(r);
        return a;
    }
    }
    a.response = HttpResponse::plain(500, "unrouted request");
    return a;
}

std::shared_ptr<const StaticAnswers::Encoded> StaticAnswers::encode(std::vector<uint8_t> bytes) {
    auto e = std::make_shared<Encoded>();
    e->gzip = gzip_compressed(bytes);
    e->identity = std::move(bytes);
    e->identity_etag = entity_tag(e->identity.data(), e->identity.size());
    e->gzip_etag = entity_tag(e->gzip.data(), e->gzip.size());
    return e;
}

// The gzipped bytes for a client that accepts them, else the bytes as they are; either way
// Vary: Accept-Encoding, and each with its own ETag (they are different bytes).
HttpResponse StaticAnswers::answer_encoded(const HttpRequest& req, const std::shared_ptr<const Encoded>& file, const char* type,
                                           const char* cache_control) {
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
std::shared_ptr<const StaticAnswers::Encoded> StaticAnswers::subtree(ImplicitTile root) {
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

void StaticAnswers::load_web_root(const std::string& dir) {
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

} // namespace patchwork::serve
