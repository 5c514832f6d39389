#include "tiles3d/georeference.hpp"

#include <cmath>

namespace patchwork {

std::array<double, 16> east_north_up_to_ecef(const Georeference& g) {
    // WGS84: semi-major axis and flattening.
    constexpr double kA = 6378137.0;
    constexpr double kF = 1.0 / 298.257223563;
    constexpr double kE2 = kF * (2.0 - kF);
    constexpr double kDegree = 3.14159265358979323846 / 180.0;
    const double phi = g.latitude_deg * kDegree, lambda = g.longitude_deg * kDegree;
    const double sp = std::sin(phi), cp = std::cos(phi), sl = std::sin(lambda), cl = std::cos(lambda);
    const double n = kA / std::sqrt(1.0 - kE2 * sp * sp);  // the prime vertical radius
    const double x = (n + g.height_m) * cp * cl, y = (n + g.height_m) * cp * sl, z = (n * (1.0 - kE2) + g.height_m) * sp;
    return {-sl,      cl,       0.0, 0.0,   // east
            -sp * cl, -sp * sl, cp,  0.0,   // north
            cp * cl,  cp * sl,  sp,  0.0,   // up
            x,        y,        z,   1.0};  // the point
}

} // namespace patchwork
