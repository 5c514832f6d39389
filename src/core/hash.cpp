#include "patchwork/hash.hpp"

#include <cstdio>

namespace patchwork {

uint64_t hash_bytes(const void* data, size_t size, uint64_t seed) {
    // Each 8-byte little-endian word goes through mix64 together with the running state; the
    // length is folded in last so that trailing zero bytes change the hash.
    const auto* bytes = static_cast<const unsigned char*>(data);
    uint64_t h = mix64(seed ^ 0x243f6a8885a308d3ull);
    size_t i = 0;
    for (; i + 8 <= size; i += 8) {
        uint64_t w = 0;
        for (int k = 0; k < 8; ++k) w |= static_cast<uint64_t>(bytes[i + k]) << (8 * k);
        h = mix64(h ^ w) + 0x9e3779b97f4a7c15ull;
    }
    uint64_t tail = 0;
    for (int k = 0; i + k < size; ++k) tail |= static_cast<uint64_t>(bytes[i + k]) << (8 * k);
    h = mix64(h ^ tail);
    return mix64(h ^ static_cast<uint64_t>(size));
}

std::string hash_hex(uint64_t h) {
    char buf[17];
    std::snprintf(buf, sizeof buf, "%016llx", static_cast<unsigned long long>(h));
    return buf;
}

} // namespace patchwork
