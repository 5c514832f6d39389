// A PNG of the viewer's last frame (--screenshot), written under a temporary name and renamed.
#pragma once

#include <string>
#include <vector>

namespace patchwork::viewer {

/// Writes `rgb` (width × height pixels, rows from the top) to `path` as PNG; throws
/// patchwork::Error naming the file when it cannot.
void write_screenshot(const std::string& path, int width, int height, const std::vector<unsigned char>& rgb);

} // namespace patchwork::viewer
