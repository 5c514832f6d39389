#include "patchwork/tile_codec.hpp"

#include "patchwork/error.hpp"
#include "patchwork/world_params.hpp"

#include <xxhash.h>
#include <zstd.h>

#include <memory>

namespace patchwork {

namespace {

constexpr uint32_t kMagic = 0x43545750u;  // "PWTC"
// A tile's canonical encoding compresses 1.5-7x with zstd (7x: water-heavy tiles); a row whose
// header claims more than 64x its payload (plus slack for tiny tiles) is not a tile, whatever
// its checksum says, and is refused before anything is allocated for it.
constexpr uint64_t kMaxRawBytes = uint64_t{1} << 28;
constexpr uint64_t kMaxRatio = 64;
constexpr uint64_t kRatioSlack = 4096;

void put32(std::vector<uint8_t>& out, size_t at, uint32_t v) {
    for (int k = 0; k < 4; ++k) out[at + k] = static_cast<uint8_t>(v >> (8 * k));
}
void put64(std::vector<uint8_t>& out, size_t at, uint64_t v) {
    for (int k = 0; k < 8; ++k) out[at + k] = static_cast<uint8_t>(v >> (8 * k));
}
uint32_t get32(std::span<const uint8_t> in, size_t at) {
    uint32_t v = 0;
    for (int k = 0; k < 4; ++k) v |= static_cast<uint32_t>(in[at + k]) << (8 * k);
    return v;
}
uint64_t get64(std::span<const uint8_t> in, size_t at) {
    uint64_t v = 0;
    for (int k = 0; k < 8; ++k) v |= static_cast<uint64_t>(in[at + k]) << (8 * k);
    return v;
}

} // namespace

std::vector<uint8_t> encode_tile(const Tile& tile) {
    const std::vector<uint8_t> raw = tile.compact_encoding();
    std::vector<uint8_t> out(kTileHeaderBytes + ZSTD_compressBound(raw.size()));
    // One compression context per thread, reused: ZSTD_compress sets one up and frees it on
    // every call (its tables are fresh memory each time). Thread-local because it is zstd's
    // context, not a stage's state: it holds no input of one call for the next, so what a thread
    // encoded before never changes a row's bytes.
    thread_local const std::unique_ptr<ZSTD_CCtx, size_t (*)(ZSTD_CCtx*)> cctx(ZSTD_createCCtx(), &ZSTD_freeCCtx);
    if (!cctx) throw Error("zstd cannot create a compression context (out of memory)");
    const size_t n = ZSTD_compressCCtx(cctx.get(), out.data() + kTileHeaderBytes, out.size() - kTileHeaderBytes, raw.data(), raw.size(), 1);
    if (ZSTD_isError(n)) throw Error(std::string("zstd cannot compress a tile: ") + ZSTD_getErrorName(n));
    out.resize(kTileHeaderBytes + n);
    put32(out, 0, kMagic);
    put32(out, 4, kTileFormatVersion);
    put32(out, 8, kGeneratorVersion);
    put32(out, 12, 0);
    put64(out, 16, raw.size());
    put64(out, 24, n);
    put64(out, 32, XXH3_64bits(out.data() + kTileHeaderBytes, n));
    return out;
}

Tile decode_tile(std::span<const uint8_t> in) {
    const auto fail = [](const std::string& why) -> Tile { throw Error("corrupt tile: " + why); };
    if (in.size() < kTileHeaderBytes) return fail("shorter than its header (" + std::to_string(in.size()) + " bytes)");
    if (get32(in, 0) != kMagic) return fail("bad magic");
    const uint32_t version = get32(in, 4);
    if (version != kTileFormatVersion && version != kTileFormatCanonical)
        return fail("format version " + std::to_string(version) + ", expected " + std::to_string(kTileFormatCanonical) + " or " +
                    std::to_string(kTileFormatVersion));
    if (get32(in, 8) != kGeneratorVersion) return fail("made by generator version " + std::to_string(get32(in, 8)));
    if (get32(in, 12) != 0) return fail("reserved header field is not 0");
    const uint64_t raw_size = get64(in, 16), payload = get64(in, 24);
    if (payload != in.size() - kTileHeaderBytes) return fail("payload size " + std::to_string(payload) + " does not match the row");
    if (raw_size > kMaxRawBytes || raw_size > payload * kMaxRatio + kRatioSlack)
        return fail("claims " + std::to_string(raw_size) + " uncompressed bytes from a payload of " + std::to_string(payload));
    const std::span<const uint8_t> body = in.subspan(kTileHeaderBytes);
    if (XXH3_64bits(body.data(), body.size()) != get64(in, 32)) return fail("checksum mismatch");
    const unsigned long long frame = ZSTD_getFrameContentSize(body.data(), body.size());
    if (frame == ZSTD_CONTENTSIZE_ERROR || frame == ZSTD_CONTENTSIZE_UNKNOWN || frame != raw_size) return fail("bad zstd frame");
    std::vector<uint8_t> raw(raw_size);
    const size_t n = ZSTD_decompress(raw.data(), raw.size(), body.data(), body.size());
    if (ZSTD_isError(n) || n != raw_size) return fail("zstd cannot decompress it");
    return version == kTileFormatCanonical ? Tile::from_canonical(raw) : Tile::from_compact(raw);
}

} // namespace patchwork
