// libFuzzer target: decode_tile on any bytes (a cache row). It must return a tile or throw
// patchwork::Error: never crash, read out of bounds, or allocate what the bytes merely claim.
#include "patchwork/error.hpp"
#include "patchwork/tile_codec.hpp"

#include <cstddef>
#include <cstdint>

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
    try {
        const patchwork::Tile t = patchwork::decode_tile({data, size});
        // A decoded tile comes back with the same canonical bits from either encoding.
        const std::vector<uint8_t> canonical = t.canonical_encoding();
        if (patchwork::Tile::from_canonical(canonical).canonical_encoding() != canonical) __builtin_trap();
        if (patchwork::Tile::from_compact(t.compact_encoding()).canonical_encoding() != canonical) __builtin_trap();
    } catch (const patchwork::Error&) {
    }
    return 0;
}
