#include "patchwork/stl.hpp"

#include "tile/face_normal.hpp"

#include <algorithm>
#include <bit>
#include <cstring>
#include <vector>

namespace patchwork {

void write_binary_stl(std::ostream& out, std::span<const glm::vec3> positions, std::span<const uint32_t> indices) {
    char header[80] = {};
    std::memcpy(header, "Patchwork binary STL", 20);
    out.write(header, sizeof header);
    const uint32_t count = static_cast<uint32_t>(indices.size() / 3);
    // Written through one buffer of a few thousand triangles, reused: a whole-mesh buffer would
    // be fresh memory as large as the file (25 MB for 500k triangles), slow to touch on a VM.
    constexpr size_t kBatch = 4096;
    constexpr size_t kTriangleBytes = 50;
    std::vector<unsigned char> buf(std::max<size_t>(4, std::min<size_t>(count, kBatch) * kTriangleBytes));
    size_t at = 0;
    const auto u32 = [&](uint32_t v) {  // little-endian, whatever the host
        for (int k = 0; k < 4; ++k) buf[at++] = static_cast<unsigned char>(v >> (8 * k));
    };
    const auto vec = [&](const glm::vec3& v) { u32(std::bit_cast<uint32_t>(v.x)), u32(std::bit_cast<uint32_t>(v.y)), u32(std::bit_cast<uint32_t>(v.z)); };
    u32(count);
    out.write(reinterpret_cast<const char*>(buf.data()), 4);
    at = 0;
    for (uint32_t t = 0; t < count; ++t) {
        const glm::vec3& a = positions[indices[3 * t]];
        const glm::vec3& b = positions[indices[3 * t + 1]];
        const glm::vec3& c = positions[indices[3 * t + 2]];
        vec(face_normal(a, b, c));
        vec(a), vec(b), vec(c);
        buf[at++] = 0, buf[at++] = 0;
        if (at + kTriangleBytes > buf.size()) {
            out.write(reinterpret_cast<const char*>(buf.data()), static_cast<std::streamsize>(at));
            at = 0;
        }
    }
    out.write(reinterpret_cast<const char*>(buf.data()), static_cast<std::streamsize>(at));
}

} // namespace patchwork
