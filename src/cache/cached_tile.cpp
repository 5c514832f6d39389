#include "patchwork/cached_tile.hpp"

#include "patchwork/build_tile.hpp"
#include "patchwork/error.hpp"
#include "patchwork/tile_codec.hpp"

namespace patchwork {

std::optional<Tile> decode_cached_tile(std::span<const uint8_t> row, TileKey key, std::string* why) {
    try {
        Tile t = decode_tile(row);
        if (t.key == key) return t;
        throw Error("corrupt tile: the row holds " + describe(t.key));
    } catch (const Error& e) {
        if (why) *why = e.what();
    }
    return std::nullopt;
}

Tile load_or_build(const std::optional<std::vector<uint8_t>>& row, const Terrain& terrain, TileKey key, const CorruptRowFn& on_corrupt,
                   bool* from_cache) {
    std::string why;
    std::optional<Tile> cached = row ? decode_cached_tile(*row, key, &why) : std::nullopt;
    if (!cached && row && on_corrupt) on_corrupt(describe(key) + ": " + why + "; building it again");
    if (from_cache) *from_cache = cached.has_value();
    if (cached) return std::move(*cached);
    BuildContext ctx;
    return build_tile(terrain, key, ctx);
}

} // namespace patchwork
