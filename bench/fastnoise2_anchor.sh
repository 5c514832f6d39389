#!/usr/bin/env bash
# Issue 14's noise anchor on this machine: FastNoise2's 6-octave Perlin fBm over 257×257 samples
# (float, the widest instruction set the CPU has, then SSE4.1), beside our batch fBm
# (BM_FbmBatchOurs: 8 octaves over 259×259, double, the scalar path's bits), one after the other.
# FastNoise2 is built from a checkout with its own CMake files; it fetches FastSIMD with CPM,
# so point it at a checkout of that too (the commit FastNoise2's src/CMakeLists.txt names).
#
# usage: bench/fastnoise2_anchor.sh FASTNOISE2_DIR FASTSIMD_DIR [BUILD_DIR]
#   e.g. git clone https://github.com/Auburn/FastNoise2 /tmp/fn2
#        git clone https://github.com/Auburn/FastSIMD /tmp/fsimd   (then check out that commit)
set -euo pipefail
[ $# -ge 2 ] || { echo "usage: $0 FASTNOISE2_DIR FASTSIMD_DIR [BUILD_DIR]" >&2; exit 2; }
fn2=$(cd "$1" && pwd) fsimd=$(cd "$2" && pwd) build=${3:-build}
[ -x "$build/bench/patchwork_bench" ] || { echo "fastnoise2_anchor: $build/bench/patchwork_bench not found (build it first)" >&2; exit 1; }
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT

cmake -S "$fn2" -B "$work/fn2" -G Ninja -DCMAKE_BUILD_TYPE=Release -DFASTNOISE2_TOOLS=OFF -DFASTNOISE2_TESTS=OFF \
      -DCPM_FastSIMD_SOURCE="$fsimd" >/dev/null
ninja -C "$work/fn2" >/dev/null
cat >"$work/anchor.cpp" <<'EOF'
#include <FastNoise/FastNoise.h>
#include <algorithm>
#include <chrono>
#include <cstdio>
#include <vector>
int main() {
    const struct { FastSIMD::FeatureSet set; const char* name; } sets[] = {{FastSIMD::FeatureSet::Max, "best"},
                                                                         {FastSIMD::FeatureSet::SSE41, "SSE4.1"}};
    for (const auto& s : sets) {
        auto fbm = FastNoise::New<FastNoise::FractalFBm>(s.set);
        fbm->SetSource(FastNoise::New<FastNoise::Perlin>(s.set));
        fbm->SetOctaveCount(6);
        std::vector<float> out(257 * 257);
        std::vector<double> ms;
        for (int r = 0; r < 400; ++r) {
            const auto a = std::chrono::steady_clock::now();
            fbm->GenUniformGrid2D(out.data(), 0.0f, 0.0f, 257, 257, 0.01f, 0.01f, 1337);
            ms.push_back(std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - a).count());
        }
        std::sort(ms.begin(), ms.end());
        std::printf("FastNoise2 %-7s 6-octave Perlin fBm, 257x257 floats: fastest %.3f ms, median %.3f ms of 400\n", s.name, ms[0],
                    ms[200]);
    }
}
EOF
config=$(dirname "$(find "$work/fn2" -name FastSIMD_FastNoise_config.h | head -n 1)")
g++ -std=c++17 -O2 -I "$fn2/include" -I "$fsimd/include" -I "$(dirname "$config")" "$work/anchor.cpp" \
    "$(find "$work/fn2" -name libFastNoise.a | head -n 1)" -o "$work/anchor"
"$work/anchor"
"$build/bench/patchwork_bench" --benchmark_filter='BM_FbmBatchOurs$' --benchmark_repetitions=3 --benchmark_report_aggregates_only=true |
    grep -E '^BM_FbmBatchOurs_(median|mean)'
