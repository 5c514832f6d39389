#include "scene/image_heightfield.hpp"

#include "patchwork/error.hpp"

#include <algorithm>
#include <cerrno>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <memory>
#include <type_traits>

#include <stb_image.h>

namespace patchwork {

namespace {

// Walks the chunks of a PNG file and throws unless every chunk fits in the bytes there are. stb
// would otherwise allocate what a chunk's length field claims (found by fuzzing: a 265-byte
// file whose IDAT claims 1.5 GB made it reserve 1.5 GB before it ran out of data).
void check_png_chunks(std::span<const uint8_t> bytes, const std::string& name) {
    static constexpr uint8_t kSignature[8] = {0x89, 'P', 'N', 'G', '\r', '\n', 0x1a, '\n'};
    if (bytes.size() < 8 || !std::equal(kSignature, kSignature + 8, bytes.begin()))
        throw Error("'" + name + "' is not a readable image: not a PNG file");
    size_t at = 8;
    while (at < bytes.size()) {
        if (bytes.size() - at < 12) throw Error("'" + name + "' is not a readable image: truncated PNG chunk");
        const uint32_t length = (uint32_t{bytes[at]} << 24) | (uint32_t{bytes[at + 1]} << 16) | (uint32_t{bytes[at + 2]} << 8) | bytes[at + 3];
        const std::string type(reinterpret_cast<const char*>(bytes.data() + at + 4), 4);
        if (length > bytes.size() - at - 12)
            throw Error("'" + name + "' is not a readable image: PNG chunk " + type + " claims " + std::to_string(length) + " bytes, " +
                        std::to_string(bytes.size() - at - 12) + " follow");
        at += 12 + static_cast<size_t>(length);
        if (type == "IEND") return;
    }
    throw Error("'" + name + "' is not a readable image: PNG without an IEND chunk");
}

} // namespace

ImageHeightfield decode_heightfield_image(std::span<const uint8_t> bytes, const std::string& name, int64_t max_pixels) {
    max_pixels = std::min(max_pixels, kMaxImagePixels);
    check_png_chunks(bytes, name);
    if (bytes.size() > static_cast<size_t>(INT32_MAX)) throw Error("image '" + name + "' is larger than 2 GiB");
    const auto* data = reinterpret_cast<const stbi_uc*>(bytes.data());
    const int size = static_cast<int>(bytes.size());
    int w = 0, h = 0, channels = 0;
    if (!stbi_info_from_memory(data, size, &w, &h, &channels))
        throw Error("'" + name + "' is not a readable image: " + stbi_failure_reason());
    // Refuse by the header, before decoding: a few hundred compressed bytes can claim an image
    // of gigabytes.
    if (w < 2 || h < 2 || w > kMaxImageSide || h > kMaxImageSide || static_cast<int64_t>(w) * h > max_pixels)
        throw Error("image '" + name + "' is " + std::to_string(w) + "x" + std::to_string(h) + ": a heightfield image must be 2 .. " +
                    std::to_string(kMaxImageSide) + " pixels a side and at most " + std::to_string(max_pixels) + " pixels");
    const bool sixteen = stbi_is_16_bit_from_memory(data, size) != 0;

    // One path for both depths: stb's 8- or 16-bit loader, values scaled to [0, 1].
    ImageHeightfield img;
    int dw = 0, dh = 0;
    const auto decode = [&](auto* pixels, double full_scale) {
        std::unique_ptr<std::remove_pointer_t<decltype(pixels)>, void (*)(void*)> px(pixels, &stbi_image_free);
        if (!px) throw Error("cannot decode image '" + name + "': " + stbi_failure_reason());
        // The pixels read below are the header's w x h: the decoded image must be that size.
        if (dw != w || dh != h) throw Error("cannot decode image '" + name + "': its size changed while decoding");
        img.values.resize(static_cast<size_t>(w) * h);
        for (size_t k = 0; k < img.values.size(); ++k) img.values[k] = static_cast<float>(px.get()[k] / full_scale);
    };
    if (sixteen) decode(stbi_load_16_from_memory(data, size, &dw, &dh, &channels, 1), 65535.0);
    else decode(stbi_load_from_memory(data, size, &dw, &dh, &channels, 1), 255.0);
    img.bit_depth = sixteen ? 16 : 8;
    img.width = w;
    img.height = h;
    return img;
}

ImageHeightfield load_heightfield_image(const std::string& path) {
    std::error_code ec;
    const auto status = std::filesystem::status(path, ec);
    if (!std::filesystem::exists(status)) throw Error("cannot open image '" + path + "': no such file");
    if (!std::filesystem::is_regular_file(status)) throw Error("cannot open image '" + path + "': not a regular file");
    // The largest image allowed holds 2^26 16-bit pixels: 128 MiB raw, and PNG never needs much
    // more than that; anything larger is refused before it is read.
    constexpr uintmax_t kMaxFileBytes = uintmax_t{256} << 20;
    const uintmax_t file_bytes = std::filesystem::file_size(path, ec);
    if (ec || file_bytes > kMaxFileBytes) throw Error(ec ? "cannot read image '" + path + "': " + ec.message() : "image '" + path + "' is larger than 256 MiB");
    std::ifstream in(path, std::ios::binary);
    if (!in) throw Error("cannot open image '" + path + "': " + std::strerror(errno));
    std::vector<uint8_t> bytes(static_cast<size_t>(file_bytes));
    in.read(reinterpret_cast<char*>(bytes.data()), static_cast<std::streamsize>(bytes.size()));
    if (in.gcount() != static_cast<std::streamsize>(bytes.size())) throw Error("cannot read image '" + path + "'");
    return decode_heightfield_image(bytes, path);
}

} // namespace patchwork
