// libFuzzer target: a heightmap image file's bytes. Either an image within the limits comes back
// (values in [0, 1]) or patchwork::Error: no crash, and no allocation beyond the size limits.
#include "patchwork/error.hpp"
#include "scene/image_heightfield.hpp"

#include <cstddef>
#include <cstdint>

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
    try {
        // At most 2^16 pixels a run (the limit check is the same code at any limit), so that
        // ten million runs fit in an hour on two cores.
        const patchwork::ImageHeightfield img = patchwork::decode_heightfield_image({data, size}, "fuzz.png", int64_t{1} << 16);
        if (img.values.size() != static_cast<size_t>(img.width) * img.height) __builtin_trap();
        for (float v : img.values)
            if (!(v >= 0.0f && v <= 1.0f)) __builtin_trap();
    } catch (const patchwork::Error&) {
    }
    return 0;
}
