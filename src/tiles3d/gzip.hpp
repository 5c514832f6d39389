// gzip (RFC 1952) of a tileset's JSON and subtree files: for a server's Content-Encoding and a
// static export's precompressed .gz siblings. zlib at its default level, with no name and a zero
// time in the header, so the same bytes always give the same .gz.
#pragma once

#include <cstdint>
#include <span>
#include <vector>

namespace patchwork {

/// `bytes` as a gzip member. Throws patchwork::Error if zlib fails (out of memory).
std::vector<uint8_t> gzip_compressed(std::span<const uint8_t> bytes);

/// The bytes a gzip member holds, at most `max_bytes` of them; throws patchwork::Error naming
/// the problem when it is not gzip, is damaged or holds more (`cache verify` reads stored ones).
std::vector<uint8_t> gzip_decompressed(std::span<const uint8_t> gz, size_t max_bytes);

} // namespace patchwork
