// Reading a tile back from a cache: one rule for every reader (bake's resume and verify, the
// viewer, serve). A cache row is hostile input (DESIGN.md §7): it is decoded with every check and
// must hold the tile it is stored under; a damaged row is reported and never returned, so the
// tile is built again instead.
#pragma once

#include "patchwork/terrain.hpp"
#include "patchwork/tile.hpp"
#include "patchwork/tile_coord.hpp"

#include <cstdint>
#include <functional>
#include <optional>
#include <span>
#include <string>
#include <vector>

namespace patchwork {

/// The tile `row` (a cache row's bytes) holds for `key`: nothing when the row is damaged or holds
/// another tile — then `why`, when given, says what is wrong ("corrupt tile: the row holds tile
/// L0 (2, 1)", or the decoder's reason). Thread-safe.
std::optional<Tile> decode_cached_tile(std::span<const uint8_t> row, TileKey key, std::string* why = nullptr);

/// Hears about a damaged row: "tile L0 (1, 1): <what is wrong>; building it again".
using CorruptRowFn = std::function<void(const std::string& message)>;

/// The tile `key` (any level): decode_cached_tile's when it has one, built otherwise (with the
/// calling thread's TileScratch); a damaged row is reported through `on_corrupt`. `from_cache`
/// says which. The caller fetches the row, so it can hold a lock on a shared connection for the
/// read alone.
Tile load_or_build(const std::optional<std::vector<uint8_t>>& row, const Terrain& terrain, TileKey key,
                   const CorruptRowFn& on_corrupt = {}, bool* from_cache = nullptr);

} // namespace patchwork
