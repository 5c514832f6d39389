#include "core/det_math.hpp"

#include <bit>
#include <cmath>
#include <cstdint>

namespace patchwork {

double det_log2(double x) {
    if (!(x > 0.0)) return -1e300;
    const int biased = static_cast<int>((std::bit_cast<uint64_t>(x) >> 52) & 0x7ff);
    if (biased != 0 && biased != 0x7ff) return det_log2_normal(x);
    int e = 0;
    const double m = std::frexp(x, &e);  // subnormal or infinite
    return det_log2_parts(m, e);
}

double det_exp2(double x) {
    if (x > 1100.0) return HUGE_VAL;
    if (x < -1100.0) return 0.0;
    if (x >= -1000.0 && x <= 1000.0) return det_exp2_moderate(x);
    double n = 0.0;
    const double p = det_exp2_parts(x, n);
    return std::ldexp(p, static_cast<int>(n));  // the result may be subnormal or infinite
}

double det_pow(double x, double y) {
    if (y == 0.0) return 1.0;
    if (!(x > 0.0)) return 0.0;
    if (x == 1.0) return 1.0;
    return det_exp2(y * det_log2(x));
}

} // namespace patchwork
