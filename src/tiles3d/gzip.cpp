#include "tiles3d/gzip.hpp"

#include "patchwork/error.hpp"

#include <zlib.h>

#include <algorithm>
#include <string>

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

std::vector<uint8_t> gzip_decompressed(std::span<const uint8_t> gz, size_t max_bytes) {
    z_stream z{};
    if (inflateInit2(&z, 15 + 16) != Z_OK) throw Error("zlib: cannot start gunzip");
    std::vector<uint8_t> out(std::min<size_t>(max_bytes, 4 * gz.size() + 1024));
    z.next_in = const_cast<Bytef*>(gz.data());
    z.avail_in = static_cast<uInt>(gz.size());
    int rc = Z_OK;
    while (rc == Z_OK) {
        if (z.total_out == out.size()) {
            if (out.size() >= max_bytes) break;
            out.resize(std::min(max_bytes, 2 * out.size()));
        }
        z.next_out = out.data() + z.total_out;
        z.avail_out = static_cast<uInt>(out.size() - z.total_out);
        rc = inflate(&z, Z_NO_FLUSH);
        if (rc == Z_BUF_ERROR && z.avail_in == 0) break;  // the input ended early
        if (rc == Z_BUF_ERROR) rc = Z_OK;                  // room to make, go on
    }
    const size_t n = z.total_out;
    inflateEnd(&z);
    if (rc != Z_STREAM_END) throw Error(rc == Z_OK ? "gzip data larger than " + std::to_string(max_bytes) + " bytes" : "damaged or truncated gzip data");
    out.resize(n);
    return out;
}

} // namespace patchwork
