// Fuzzes patchwork serve's router (src/serve/request_path.cpp) with any request target and
// its percent-decoding (percent_decoded). Whatever comes in, the route must keep its promises: a tile or subtree
// route names something the tileset holds, a web file name has no '.'/'..' segment, no
// leading '/' and only the allowed characters, and a refusal is a 400 or 404 with one line.
#include "serve/request_path.hpp"

#include "patchwork/world_params.hpp"

#include <cstdint>
#include <cstdlib>
#include <string>

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
    static const patchwork::Terrain terrain{patchwork::WorldParams{}};
    static const patchwork::ImplicitTileset tileset(terrain, 9);
    const std::string target(reinterpret_cast<const char*>(data), size);
    const std::string path = patchwork::serve::percent_decoded(target);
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
