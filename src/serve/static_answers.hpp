// StaticAnswers: everything `patchwork serve` answers without a tile's content, at once, on the
// event loop — OPTIONS (CORS preflight), the methods it refuses (405), /healthz, /metrics,
// /height (ground_heights.hpp), tileset.json, the subtree files and the web viewer's files, each
// with its ETag, its If-None-Match (304) and, for the tileset and subtrees, gzip for a client
// that takes it — and the route of a tile, which the server answers from its TileSource. Apart from the server so
// that the fuzz target drives the real routing in memory (fuzz/fuzz_http_request.cpp).
#pragma once

#include "serve/http_message.hpp"
#include "serve/request_path.hpp"
#include "tiles3d/implicit_tileset.hpp"

#include <cstdint>
#include <functional>
#include <map>
#include <memory>
#include <mutex>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

namespace patchwork::serve {

/// "public, max-age=31536000, immutable": tiles and subtrees never change for a URL.
inline constexpr const char* kImmutable = "public, max-age=31536000, immutable";

/// Whether an Accept-Encoding header admits gzip: a "gzip" or "*" coding whose q is not 0.
bool accepts_gzip(std::string_view header);
/// Whether the request's If-None-Match names `etag` (or is *): the client's copy is current.
bool not_modified(const HttpRequest& request, const std::string& etag);
/// An answer whose body is `size` bytes at `data`, kept alive by `owner`.
HttpResponse shared_body(std::shared_ptr<const void> owner, const void* data, size_t size, const char* type);

class StaticAnswers {
public:
    /// What a request gets: the response, or (`tile` set) the tile whose content answers it.
    struct Answer {
        HttpResponse response;
        std::optional<Route> tile;
        bool refused = false;  ///< a 4xx the router or the method check gave
        bool subtree = false;  ///< a subtree file
    };

    /// Loads the web root's files (empty: none; throws patchwork::Error naming a directory it
    /// cannot read or one too large to be a web viewer's) and encodes tileset.json. `tileset`
    /// must outlive this; `metrics` makes the /metrics page when asked.
    StaticAnswers(const ImplicitTileset& tileset, const std::string& web_root, std::function<std::string()> metrics);

    /// The answer to `request`. Thread-safe.
    Answer answer(const HttpRequest& request);
    size_t web_files() const { return web_.size(); }

private:
    struct WebFile {
        std::string bytes, type, etag;
    };
    // A file in both encodings a client may ask for: as it is, and gzipped.
    struct Encoded {
        std::vector<uint8_t> identity, gzip;
        std::string identity_etag, gzip_etag;
    };
    void load_web_root(const std::string& dir);
    static std::shared_ptr<const Encoded> encode(std::vector<uint8_t> bytes);
    static HttpResponse answer_encoded(const HttpRequest& request, const std::shared_ptr<const Encoded>& file, const char* type,
                                       const char* cache_control);
    std::shared_ptr<const Encoded> subtree(ImplicitTile root);

    const ImplicitTileset& tileset_;
    std::function<std::string()> metrics_;
    std::map<std::string, std::shared_ptr<const WebFile>> web_;
    std::shared_ptr<const Encoded> tileset_json_;
    std::mutex subtrees_mutex_;
    std::map<ImplicitTile, std::shared_ptr<const Encoded>> subtrees_;  // made once each (bounded)
};

} // namespace patchwork::serve
