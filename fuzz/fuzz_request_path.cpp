// Fuzzes patchwork serve's router (src/serve/request_path.cpp) with any request target and
// its percent-decoding. Whatever comes in, the route must keep its promises: a tile or subtree
// route names something the tileset holds, a web file name has no '.'/'..' segment, no
// leading '/' and only the allowed characters, and a refusal is a 400 or 404 with one line.
#include "serve/request_path.hpp"

#include "patchwork/world_params.hpp"

#include <cstdint>
#include <cstdlib>
#include <string>

namespace {

std::string percent_decode(const std::string& s) {
    std::string out;
    for (size_t i = 0; i < s.size(); ++i) {
        const auto hex = [](char c) { return c >= '0' && c <= '9' ? c - '0' : c >= 'a' && c <= 'f' ? c - 'a' + 10 : c >= 'A' && c <= 'F' ? c - 'A' + 10 : -1; };
        if (s[i] == '%' && i + 2 < s.size() && hex(s[i + 1]) >= 0 && hex(s[i + 2]) >= 0) {
            out.push_back(static_cast<char>(hex(s[i + 1]) * 16 + hex(s[i + 2])));
            i += 2;
        } else {
            out.push_back(s[i]);
        }
    }
    return out;
}

} // namespace

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
    static const patchwork::Terrain terrain{patchwork::WorldParams{}};
    static const patchwork::ImplicitTileset tileset(terrain, 9);
    const std::string target(reinterpret_cast<const char*>(data), size);
    const std::string path = percent_decode(target);
    const patchwork::serve::Route r = patchwork::serve::route_request(target, path, tileset);
    using patchwork::serve::RouteKind;
    switch (r.kind) {
    case RouteKind::Tile:
        if (!tileset.content_available(r.tile)) std::abort();
        break;
    case RouteKind::Subtree:
        if (!tileset.is_subtree_root(r.tile) || !tileset.tile_available(r.tile)) std::abort();
        (void)tileset.subtree_file(r.tile);
        break;
    case RouteKind::WebFile: {
        if (r.file.empty() || r.file[0] == '/') std::abort();
        if (r.file.find_first_not_of("abcdefghijklmnopqrstuvwxyzABCDEFGHIJKLMNOPQRSTUVWXYZ0123456789._/-") != std::string::npos) std::abort();
        const std::string slashed = "/" + r.file + "/";
        if (slashed.find("/../") != std::string::npos || slashed.find("/./") != std::string::npos) std::abort();
        break;
    }
    case RouteKind::Refused:
        if ((r.status != 400 && r.status != 404) || r.reason.empty() || r.reason.find('\n') != std::string::npos) std::abort();
        break;
    case RouteKind::Tileset:
        if (path.find("tileset.json") == std::string::npos) std::abort();
        break;
    }
    return 0;
}
