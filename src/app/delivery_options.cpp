#include "app/delivery_options.hpp"

#include <charconv>
#include <cmath>
#include <vector>

namespace patchwork::cli {

Georeference parse_georeference(const std::string& text) {
    const auto bad = [&](const std::string& why) { return UsageError("--georeference " + text + ": " + why); };
    std::vector<double> v;
    const char* p = text.data();
    const char* end = text.data() + text.size();
    while (true) {
        double x = 0.0;
        const auto r = std::from_chars(p, end, x);
        if (r.ec != std::errc() || !std::isfinite(x)) throw bad("expected LAT,LON or LAT,LON,HEIGHT (degrees, degrees, metres)");
        v.push_back(x + 0.0);  // −0 is 0
        p = r.ptr;
        if (p == end) break;
        if (*p != ',' || v.size() == 3) throw bad("expected LAT,LON or LAT,LON,HEIGHT (degrees, degrees, metres)");
        ++p;
    }
    if (v.size() < 2) throw bad("expected LAT,LON or LAT,LON,HEIGHT (degrees, degrees, metres)");
    if (v[0] < -90.0 || v[0] > 90.0) throw bad("the latitude must lie in [-90, 90] degrees");
    if (v[1] < -180.0 || v[1] > 180.0) throw bad("the longitude must lie in [-180, 180] degrees");
    const double h = v.size() == 3 ? v[2] : 0.0;
    if (h < -11000.0 || h > 100000.0) throw bad("the height must lie in [-11000, 100000] metres above the ellipsoid");
    return {v[0], v[1], h};
}

void add_delivery_options(CommandLine& cl, TilesetDelivery& delivery, const std::string& compression_default) {
    cl.value(
          "compression", delivery.compression,
          [](const std::string& t) {
              const std::optional<TileCompression> c = parse_tile_compression(t);
              if (!c) throw UsageError("--compression " + t + ": expected meshopt or none");
              return *c;
          },
          "meshopt|none",
          "tile content: meshopt (quantized positions, EXT_meshopt_compression; CesiumJS, three.js, Cesium for Unreal and Unity "
          "decode it) or none (floats, uncompressed: any glTF reader)")
        .default_text(compression_default);
    cl.value(
          "georeference", delivery.georeference, [](const std::string& t) { return std::optional(parse_georeference(t)); }, "LAT,LON[,HEIGHT]",
          "place the world's origin on the globe (WGS84 degrees, metres above the ellipsoid): the root's east-north-up transform")
        .default_text("none: the tileset's own frame");
}

} // namespace patchwork::cli
