// The names of a tile GLB's encodings (tile_glb.hpp), apart from the writer so that what only
// routes URLs (the tileset, the fuzzed request path) does not link the GLB writer.
#include "patchwork/tile_glb.hpp"

namespace patchwork {

std::string_view to_string(TileCompression c) { return c == TileCompression::Meshopt ? "meshopt" : "none"; }

std::optional<TileCompression> parse_tile_compression(std::string_view name) {
    if (name == "meshopt") return TileCompression::Meshopt;
    if (name == "none") return TileCompression::None;
    return std::nullopt;
}

std::string encoding_name(TileCompression c) { return std::string(to_string(c)) + std::to_string(kTileGlbEncoding); }

} // namespace patchwork
