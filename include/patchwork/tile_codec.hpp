// The stored form of a tile (the cache's rows): a versioned header, the tile's compact encoding
// compressed with zstd, and an xxHash (XXH3-64) checksum of the compressed payload.
//
//   offset  size  field
//   0       4     magic "PWTC"
//   4       4     format version (kTileFormatVersion)
//   8       4     generator version (kGeneratorVersion)
//   12      4     reserved, 0
//   16      8     uncompressed size (bytes)
//   24      8     payload size (bytes, = everything after the header)
//   32      8     XXH3-64 of the payload
//   40      …     zstd frame of Tile::compact_encoding() (format 2) or of
//                 Tile::canonical_encoding() (format 1, the first caches' rows: still read)
//
// Decoding checks all of it and never reads past the buffer, whatever the bytes; an uncompressed
// size above 256 MiB or 64 times the payload is refused before anything is allocated for it.
#pragma once

#include "patchwork/tile.hpp"

#include <cstdint>
#include <span>
#include <vector>

namespace patchwork {

inline constexpr uint32_t kTileFormatVersion = 2;    ///< what encode_tile writes
inline constexpr uint32_t kTileFormatCanonical = 1;  ///< the first format, still decoded
inline constexpr size_t kTileHeaderBytes = 40;

/// Encodes `tile` (its compact encoding) with zstd level 1: the fastest level, and on tiles no
/// larger than level 3 (measured on the default world: 5.64 KB against 5.75 KB a tile, in
/// format 1).
std::vector<uint8_t> encode_tile(const Tile& tile);

/// Decodes a stored tile; any mismatch (size, magic, version, checksum, zstd, contents) throws
/// patchwork::Error saying which.
Tile decode_tile(std::span<const uint8_t> bytes);

} // namespace patchwork
