// What an HTTP request path names in the 3D Tiles layout (implicit_tileset.hpp), decided
// before anything is read or built. A pure function of the path, so it is fuzzed on its own
// (fuzz/fuzz_request_path.cpp).
//
// Nothing outside the web root can ever be named: a path containing a `.` or `..` segment, a
// backslash, a NUL or control character, or anything but [A-Za-z0-9._/-] is refused here (400) — both the raw request target and its percent-decoded
// form are checked, so `%2e%2e` is refused like `..` — and web files are looked up by exact name
// in the set the server loaded at start (tile_server.cpp), never on disk per request. Runs of
// '/' read as one (clients join base and relative URLs with an extra slash).
#pragma once

#include "tiles3d/implicit_tileset.hpp"

#include <string>
#include <string_view>

namespace patchwork::serve {

enum class RouteKind {
    Tileset,  ///< /tileset.json
    Subtree,  ///< /subtrees/{subtree id}/{level}/{x}/{y}.subtree
    Tile,     ///< /tiles/{content id}/{level}/{x}/{y}.glb
    WebFile,  ///< anything else that passes the checks: a file of the web viewer
    Refused,  ///< status and reason say why
};

struct Route {
    RouteKind kind = RouteKind::Refused;
    ImplicitTile tile;   ///< Subtree, Tile
    TileCompression compression = TileCompression::Meshopt;  ///< Tile: the one its content id names
    std::string file;    ///< WebFile: the name relative to the web root ("index.html" for /)
    int status = 0;      ///< Refused: 400 (malformed) or 404 (well formed, but no such thing)
    std::string reason;  ///< Refused: one line
};

/// `target` with each %XX (two hex digits) replaced by its byte; a '%' not followed by two hex
/// digits is kept as it is (and then refused by route_request). '+' is left alone: it means a
/// space only in a query string, which the router never sees.
std::string percent_decoded(std::string_view target);

/// Routes `target` (the request target as sent, without the query string) and `path` (its
/// percent-decoded form) against `tileset`.
Route route_request(std::string_view target, std::string_view path, const ImplicitTileset& tileset);

} // namespace patchwork::serve
