#include "viewer/screenshot.hpp"

#include "patchwork/atomic_file.hpp"
#include "patchwork/error.hpp"

#include <stb_image_write.h>

namespace patchwork::viewer {

void write_screenshot(const std::string& path, int width, int height, const std::vector<unsigned char>& rgb) {
    AtomicFile out(path);
    const auto write = [](void* stream, void* data, int size) { static_cast<std::ostream*>(stream)->write(static_cast<const char*>(data), size); };
    if (!stbi_write_png_to_func(write, &out.stream(), width, height, 3, rgb.data(), width * 3))
        throw Error("cannot write screenshot '" + path + "': the PNG encoder failed");
    out.finish();
    out.commit();
}

} // namespace patchwork::viewer
