// Noise: our batch fBm (Fbm::grid) against glm::simplex fBm with the same octaves over the same
// grid (the default tile's 259×259 samples, 8 octaves), in one run.
#include "patchwork/noise.hpp"
#include "world/terrain_scratch.hpp"
#include "patchwork/world_params.hpp"

#include <benchmark/benchmark.h>
#include <glm/gtc/noise.hpp>

using namespace patchwork;

namespace {

constexpr int kGrid = 259;
constexpr int kOctaves = 8;

void BM_FbmBatchOurs(benchmark::State& st) {
    const Fbm fbm(1, HashPurpose::DetailGradient, kOctaves, 1024.0, 1024.0, 2.0, 0.5);
    FbmScratch scratch;
    std::vector<double> out(kGrid * kGrid);
    int64_t k = 0;
    for (auto _ : st) {
        fbm.grid(k * 256, 0, kGrid, kGrid, out.data(), scratch);
        benchmark::DoNotOptimize(out.data());
        ++k;
    }
    st.counters["ns/sample"] = benchmark::Counter(static_cast<double>(k) * kGrid * kGrid, benchmark::Counter::kIsRate | benchmark::Counter::kInvert);
}
BENCHMARK(BM_FbmBatchOurs)->Unit(benchmark::kMillisecond);

void BM_FbmScalarOurs(benchmark::State& st) {
    const Fbm fbm(1, HashPurpose::DetailGradient, kOctaves, 1024.0, 1024.0, 2.0, 0.5);
    std::vector<double> out(kGrid * kGrid);
    int64_t k = 0;
    for (auto _ : st) {
        for (int i = 0; i < kGrid; ++i)
            for (int j = 0; j < kGrid; ++j) out[i * kGrid + j] = fbm.at({k * 256 + j, i, 0.0, 0.0});
        benchmark::DoNotOptimize(out.data());
        ++k;
    }
}
BENCHMARK(BM_FbmScalarOurs)->Unit(benchmark::kMillisecond);

void BM_FbmGlmSimplex(benchmark::State& st) {
    std::vector<double> out(kGrid * kGrid);
    int64_t k = 0;
    for (auto _ : st) {
        for (int i = 0; i < kGrid; ++i)
            for (int j = 0; j < kGrid; ++j) {
                float sum = 0.0f, amp = 1.0f, freq = 1.0f / 1024.0f;
                for (int o = 0; o < kOctaves; ++o) {
                    sum += amp * glm::simplex(glm::vec2(static_cast<float>(k * 256 + j) * freq, static_cast<float>(i) * freq));
                    amp *= 0.5f;
                    freq *= 2.0f;
                }
                out[i * kGrid + j] = sum;
            }
        benchmark::DoNotOptimize(out.data());
        ++k;
    }
}
BENCHMARK(BM_FbmGlmSimplex)->Unit(benchmark::kMillisecond);

} // namespace
