#include "tiles3d/gzip.hpp"

#include "patchwork/error.hpp"

#include <zlib.h>

namespace patchwork {

namespace {

// zlib's default level: within 1% of its best on tiles and tilesets, and two to three times
// faster on the larger tiles.
constexpr int kLevel = 6;

} // namespace

std::vector<uint8_t> gzip_compressed(std::span<const uint8_t> bytes) {
    z_stream z{};
    // 15 window bits + 16: a gzip header and trailer instead of zlib's; deflateInit2 writes no
    // name and a zero time.
    if (deflateInit2(&z, kLevel, Z_DEFLATED, 15 + 16, 8, Z_DEFAULT_STRATEGY) != Z_OK) throw Error("zlib: cannot start gzip");
    std::vector<uint8_t> out(deflateBound(&z, static_cast<uLong>(bytes.size())) + 32);
    z.next_in = const_cast<Bytef*>(bytes.data());
    z.avail_in = static_cast<uInt>(bytes.size());
    z.next_out = out.data();
    z.avail_out = static_cast<uInt>(out.size());
    const int rc = deflate(&z, Z_FINISH);
    const size_t n = z.total_out;
    deflateEnd(&z);
    if (rc != Z_STREAM_END) throw Error("zlib: gzip failed");
    out.resize(n);
    return out;
}

} // namespace patchwork
