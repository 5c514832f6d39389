#include "patchwork/stl.hpp"

#include "patchwork/shade.hpp"

#include <bit>
#include <cstring>
#include <vector>

namespace patchwork {

void write_binary_stl(std::ostream& out, std::span<const glm::vec3> positions, std::span<const uint32_t> indices) {
    char header[80] = {};
    std::memcpy(header, "Patchwork binary STL", 20);
    out.write(header, sizeof header);
    const uint32_t count = static_cast<uint32_t>(indices.size() / 3);
    std::vector<unsigned char> buf;
    buf.reserve(4 + static_cast<size_t>(count) * 50);
    const auto u32 = [&](uint32_t v) {
        for (int k = 0; k < 4; ++k) buf.push_back(static_cast<unsigned char>(v >> (8 * k)));
    };
    const auto vec = [&](const glm::vec3& v) { u32(std::bit_cast<uint32_t>(v.x)), u32(std::bit_cast<uint32_t>(v.y)), u32(std::bit_cast<uint32_t>(v.z)); };
    u32(count);
    for (uint32_t t = 0; t < count; ++t) {
        const glm::vec3& a = positions[indices[3 * t]];
        const glm::vec3& b = positions[indices[3 * t + 1]];
        const glm::vec3& c = positions[indices[3 * t + 2]];
        vec(face_normal(a, b, c));
        vec(a), vec(b), vec(c);
        buf.push_back(0), buf.push_back(0);
    }
    out.write(reinterpret_cast<const char*>(buf.data()), static_cast<std::streamsize>(buf.size()));
}

} // namespace patchwork
