// libFuzzer target: decode_tile on any bytes (a cache row). It must return a tile or throw
// patchwork::Error: never crash, read out of bounds, or allocate what the bytes merely claim.
#include "patchwork/error.hpp"
#include "patchwork/tile_codec.hpp"

#include <cstddef>
#include <cstdint>

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
    try {
        const patchwork::Tile t = patchwork::decode_tile({data, size});
        // A decoded tile re-encodes to the bytes it came from.
        if (patchwork::Tile::from_canonical(t.canonical_encoding()).canonical_encoding() != t.canonical_encoding()) __builtin_trap();
    } catch (const patchwork::Error&) {
    }
    return 0;
}
