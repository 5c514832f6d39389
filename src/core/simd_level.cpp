#include "core/simd_level.hpp"

#include "patchwork/error.hpp"

#include <algorithm>

namespace patchwork {

namespace {

SimdLevel best_level() {
#if defined(PATCHWORK_SIMD_X86)
    __builtin_cpu_init();
    if (__builtin_cpu_supports("avx512f") && __builtin_cpu_supports("avx512dq") && __builtin_cpu_supports("avx512vl"))
        return SimdLevel::Avx512;
    if (__builtin_cpu_supports("avx2")) return SimdLevel::Avx2;
#endif
    return SimdLevel::Baseline;
}

SimdLevel& current() {
    static SimdLevel level = best_level();
    return level;
}

} // namespace

SimdLevel simd_level() { return current(); }

std::vector<SimdLevel> supported_simd_levels() {
    std::vector<SimdLevel> levels = {SimdLevel::Baseline};
    const SimdLevel best = best_level();
    if (best == SimdLevel::Avx2 || best == SimdLevel::Avx512) levels.push_back(SimdLevel::Avx2);
    if (best == SimdLevel::Avx512) levels.push_back(SimdLevel::Avx512);
    return levels;
}

void set_simd_level(SimdLevel level) {
    const std::vector<SimdLevel> ok = supported_simd_levels();
    if (std::find(ok.begin(), ok.end(), level) == ok.end())
        throw Error(std::string("this CPU cannot run the ") + simd_level_name(level) + " kernels");
    current() = level;
}

const char* simd_level_name(SimdLevel level) {
    switch (level) {
    case SimdLevel::Baseline: return "baseline";
    case SimdLevel::Avx2: return "avx2";
    case SimdLevel::Avx512: return "avx512";
    }
    return "?";
}

} // namespace patchwork
