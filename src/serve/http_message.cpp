#include "serve/http_message.hpp"

#include "patchwork/hash.hpp"

#include <algorithm>
#include <cctype>

namespace patchwork::serve {

namespace {

bool same_name(std::string_view a, std::string_view b) {
    return a.size() == b.size() &&
           std::equal(a.begin(), a.end(), b.begin(), [](char x, char y) { return std::tolower(static_cast<unsigned char>(x)) == std::tolower(static_cast<unsigned char>(y)); });
}

} // namespace

std::string entity_tag_of_hash(uint64_t hash) {
    std::string tag(1, '"');
    tag += hash_hex(hash);
    tag += '"';
    return tag;
}

std::string entity_tag(const void* data, size_t size) { return entity_tag_of_hash(hash_bytes(data, size)); }

std::string_view HttpRequest::header(std::string_view name) const {
    for (const auto& [n, v] : headers)
        if (same_name(n, name)) return v;
    return {};
}

size_t HttpRequest::header_count(std::string_view name) const {
    return static_cast<size_t>(std::count_if(headers.begin(), headers.end(), [&](const auto& h) { return same_name(h.first, name); }));
}

HttpResponse HttpResponse::plain(int status, std::string reason) {
    HttpResponse r;
    r.status = status;
    r.text = std::move(reason) + "\n";
    r.set("Content-Type", "text/plain; charset=utf-8");
    return r;
}

const char* reason_phrase(int status) {
    switch (status) {
    case 200: return "OK";
    case 204: return "No Content";
    case 304: return "Not Modified";
    case 400: return "Bad Request";
    case 404: return "Not Found";
    case 405: return "Method Not Allowed";
    case 408: return "Request Timeout";
    case 429: return "Too Many Requests";
    case 431: return "Request Header Fields Too Large";
    case 500: return "Internal Server Error";
    case 503: return "Service Unavailable";
    default: return "Unknown";
    }
}

std::string response_head(const HttpResponse& r, bool keep_alive) {
    std::string h = "HTTP/1.1 " + std::to_string(r.status) + " " + reason_phrase(r.status) + "\r\n";
    for (const auto& [name, value] : r.headers) h += name + ": " + value + "\r\n";
    // 204 and 304 have no body and no length (RFC 9110 8.6: a 304 may state the 200's length,
    // but clients do not need it); everything else states its length, HEAD the GET's.
    if (r.status != 204 && r.status != 304) h += "Content-Length: " + std::to_string(r.size()) + "\r\n";
    h += keep_alive ? "Connection: keep-alive\r\n" : "Connection: close\r\n";
    h += "\r\n";
    return h;
}

} // namespace patchwork::serve
