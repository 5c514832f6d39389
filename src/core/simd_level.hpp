// The instruction set the vectorised kernels run with, chosen once at run time from the CPU.
//
// The height function's batch path (Fbm::grid) is compiled once per level: the compiler
// vectorises the same source at 2 (baseline x86-64 SSE2, or arm64 NEON), 4 (AVX2) or 8 (AVX-512)
// doubles. The arithmetic is IEEE addition and multiplication lane by lane, never contracted
// (-ffp-contract=off) or reassociated (no fast-math), so every level gives the same bits as the
// scalar path (Fbm::at); tests/world/test_height_function.cpp checks each level this CPU supports.
#pragma once

#include <vector>

// The attributes that compile a kernel for AVX2 or AVX-512 (512-bit vectors: GCC's
// prefer-vector-width, clang's min_vector_width). x86-64 with GCC or clang only.
#if defined(__x86_64__) && (defined(__GNUC__) || defined(__clang__))
#define PATCHWORK_SIMD_X86 1
#define PATCHWORK_TARGET_AVX2 [[gnu::target("avx2")]]
#if defined(__clang__)
#define PATCHWORK_TARGET_AVX512 [[gnu::target("avx512f,avx512dq,avx512vl"), clang::min_vector_width(512)]]
#else
#define PATCHWORK_TARGET_AVX512 [[gnu::target("avx512f,avx512dq,avx512vl,prefer-vector-width=512")]]
#endif
#define PATCHWORK_KERNELS(name) name##_baseline, name##_avx2, name##_avx512
#else
#define PATCHWORK_KERNELS(name) name##_baseline, name##_baseline, name##_baseline
#endif

namespace patchwork {

enum class SimdLevel {
    Baseline,  ///< what the build targets: SSE2 on x86-64, NEON on arm64, scalar elsewhere
    Avx2,      ///< x86-64 with AVX2
    Avx512,    ///< x86-64 with AVX-512 F, DQ and VL
};

/// The level in use: the best this CPU supports, unless set_simd_level() chose another.
SimdLevel simd_level();

/// Every level this CPU can run, Baseline first.
std::vector<SimdLevel> supported_simd_levels();

/// Chooses the level (tests and benchmarks); it must be one of supported_simd_levels().
/// Not thread-safe: call it while no tile is being built.
void set_simd_level(SimdLevel level);

/// "baseline", "avx2" or "avx512".
const char* simd_level_name(SimdLevel level);

/// The one place a level picks its kernel: of the same kernel compiled once per level, the one
/// for simd_level(). Call it as kernel_for_level(PATCHWORK_KERNELS(name)) for functions named
/// name_baseline, name_avx2 and name_avx512 (the last two exist on x86-64 only; elsewhere the
/// baseline stands for all three).
template <class Fn>
Fn kernel_for_level(Fn baseline, [[maybe_unused]] Fn avx2, [[maybe_unused]] Fn avx512) {
#if defined(PATCHWORK_SIMD_X86)
    switch (simd_level()) {
    case SimdLevel::Avx512: return avx512;
    case SimdLevel::Avx2: return avx2;
    case SimdLevel::Baseline: break;
    }
#endif
    return baseline;
}

} // namespace patchwork
