#include "patchwork/image_heightfield.hpp"

#include "patchwork/error.hpp"

#include <cerrno>
#include <cstdio>
#include <cstring>
#include <memory>

#include <stb_image.h>

namespace patchwork {

ImageHeightfield load_heightfield_image(const std::string& path) {
    std::unique_ptr<FILE, int (*)(FILE*)> file(std::fopen(path.c_str(), "rb"), &std::fclose);
    if (!file) throw Error("cannot open image '" + path + "': " + std::strerror(errno));
    int w = 0, h = 0, channels = 0;
    if (!stbi_info_from_file(file.get(), &w, &h, &channels))
        throw Error("'" + path + "' is not a readable image: " + stbi_failure_reason());
    const bool sixteen = stbi_is_16_bit_from_file(file.get()) != 0;

    ImageHeightfield img;
    if (sixteen) {
        std::unique_ptr<stbi_us, void (*)(void*)> px(stbi_load_from_file_16(file.get(), &w, &h, &channels, 1), &stbi_image_free);
        if (!px) throw Error("cannot decode image '" + path + "': " + stbi_failure_reason());
        img.values.resize(static_cast<size_t>(w) * h);
        for (size_t k = 0; k < img.values.size(); ++k) img.values[k] = static_cast<float>(px.get()[k] / 65535.0);
        img.bit_depth = 16;
    } else {
        std::unique_ptr<stbi_uc, void (*)(void*)> px(stbi_load_from_file(file.get(), &w, &h, &channels, 1), &stbi_image_free);
        if (!px) throw Error("cannot decode image '" + path + "': " + stbi_failure_reason());
        img.values.resize(static_cast<size_t>(w) * h);
        for (size_t k = 0; k < img.values.size(); ++k) img.values[k] = static_cast<float>(px.get()[k] / 255.0);
        img.bit_depth = 8;
    }
    if (w < 2 || h < 2) throw Error("image '" + path + "' is " + std::to_string(w) + "x" + std::to_string(h) + ": a heightfield needs at least 2x2 pixels");
    img.width = w;
    img.height = h;
    return img;
}

} // namespace patchwork
