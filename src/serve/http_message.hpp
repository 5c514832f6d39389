// The HTTP/1.1 messages `patchwork serve` reads and writes, as plain data: what a handler sees of
// a request, and the response it gives, whose body may be shared bytes sent without a copy.
#pragma once

#include <cstddef>
#include <cstdint>
#include <memory>
#include <string>
#include <string_view>
#include <utility>
#include <vector>

namespace patchwork::serve {

/// A request whose head has been read in full (the server answers only GET, HEAD and OPTIONS,
/// which carry no body).
struct HttpRequest {
    std::string method;  ///< as sent ("GET")
    std::string target;  ///< as sent, query string included ("/tiles/9/1/2.glb?v=1")
    int version = 11;    ///< 10 or 11
    std::vector<std::pair<std::string, std::string>> headers;  ///< in order, names as sent

    /// The first value of header `name` (any case), or an empty view.
    std::string_view header(std::string_view name) const;
    /// How many times header `name` (any case) is present.
    size_t header_count(std::string_view name) const;
};

/// A response. The body is `body_size` bytes at `body_data`, kept alive by `body_owner` (a
/// tile's content, a web file), or `text` when the handler made it.
struct HttpResponse {
    int status = 200;
    std::vector<std::pair<std::string, std::string>> headers;  ///< besides Content-Length and Connection
    std::string text;
    std::shared_ptr<const void> body_owner;
    const uint8_t* body_data = nullptr;
    size_t body_size = 0;
    bool close = false;  ///< close the connection after this response

    /// A response of `status` whose body is one line of text/plain: `reason` and a newline.
    static HttpResponse plain(int status, std::string reason);
    void set(std::string name, std::string value) { headers.emplace_back(std::move(name), std::move(value)); }
    /// The body's bytes, whichever holds them.
    const uint8_t* data() const { return body_owner ? body_data : reinterpret_cast<const uint8_t*>(text.data()); }
    size_t size() const { return body_owner ? body_size : text.size(); }
};

/// The strong ETag naming these bytes and no others: their hash (hash_bytes), quoted.
std::string entity_tag(const void* data, size_t size);
/// The same from the bytes' hash_bytes, already known.
std::string entity_tag_of_hash(uint64_t hash);

/// "OK", "Not Found", ...: the reason phrase of `status` ("Unknown" for one this server never sends).
const char* reason_phrase(int status);

/// The response's status line and headers, Content-Length and Connection included, ending with
/// the empty line (for HEAD too: it states the length of the body it leaves out).
std::string response_head(const HttpResponse& response, bool keep_alive);

} // namespace patchwork::serve
