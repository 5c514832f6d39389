// The adaptive mesher against hmm's figures on the reference heightmaps (data-files/heightmaps), one
// row per (map, max error): triangles, max error and RMSE checked over every pixel, and the
// median meshing time. hmm's own figures, measured on this machine, are printed beside ours.
#include "tile/image_mesher.hpp"
#include "tile/mesh_error.hpp"

#include <benchmark/benchmark.h>
#include <stb_image.h>

#include <algorithm>
#include <cstdio>
#include <map>
#include <memory>
#include <string>

using namespace patchwork;

namespace {

struct Reference {
    const char* map;
    double max_error;
    int hmm_triangles;
    double hmm_rmse;
    double hmm_ms;
};

constexpr Reference kRows[] = {
    {"ref-tile257", 0.01, 1550, 0.00337, 3.5},    {"ref-tile257", 0.005, 3620, 0.00174, 5.8},
    {"ref-tile257", 0.002, 10024, 0.00075, 12.7}, {"ref-tile257", 0.001, 18799, 0.00037, 24.7},
    {"ref-world1025", 0.005, 104686, 0.00176, 209}, {"ref-world1025", 0.001, 496083, 0.00036, 843},
};

struct Image {
    int w = 0, h = 0;
    std::vector<float> v;
    GridView view() const { return {w, h, v.data(), static_cast<size_t>(w)}; }
};

const Image& load(const std::string& name) {
    static std::map<std::string, Image> cache;
    auto it = cache.find(name);
    if (it != cache.end()) return it->second;
    Image img;
    const std::string path = std::string(PATCHWORK_HEIGHTMAPS) + "/" + name + ".png";
    int c = 0;
    std::unique_ptr<stbi_us, void (*)(void*)> px(stbi_load_16(path.c_str(), &img.w, &img.h, &c, 1), &stbi_image_free);
    if (px) {
        img.v.resize(static_cast<size_t>(img.w) * img.h);
        for (size_t k = 0; k < img.v.size(); ++k) img.v[k] = static_cast<float>(px.get()[k] / 65535.0);
    }
    return cache.emplace(name, std::move(img)).first->second;
}

void BM_MeshImage(benchmark::State& st) {
    const Reference& ref = kRows[st.range(0)];
    const Image& img = load(ref.map);
    if (img.v.empty()) {
        st.SkipWithError((std::string("cannot read ") + PATCHWORK_HEIGHTMAPS + "/" + ref.map + ".png").c_str());
        return;
    }
    ImageMesh m;
    for (auto _ : st) {
        m = mesh_image(img.view(), ref.max_error, 0);
        st.SetIterationTime(m.mesh_ms / 1000.0);
    }
    std::vector<glm::vec3> in_grid(m.positions.size());
    for (size_t k = 0; k < m.positions.size(); ++k)
        in_grid[k] = glm::vec3(m.positions[k].x, m.positions[k].z, static_cast<float>(img.h - 1) - m.positions[k].y);
    const MeshError err = measure_grid_error(img.view(), in_grid, m.indices);
    st.SetLabel(std::string(ref.map) + " e=" + std::to_string(ref.max_error));
    st.counters["triangles"] = static_cast<double>(m.indices.size() / 3);
    st.counters["tri_vs_hmm"] = static_cast<double>(m.indices.size() / 3) / ref.hmm_triangles;
    st.counters["max_err"] = err.max_m;
    st.counters["rmse"] = err.rms_m;
    st.counters["hmm_ms"] = ref.hmm_ms;
}
BENCHMARK(BM_MeshImage)->DenseRange(0, 5)->UseManualTime()->Unit(benchmark::kMillisecond)
    ->Repetitions(5)->ReportAggregatesOnly(true)->ComputeStatistics("min", [](const std::vector<double>& v) {
        return *std::min_element(v.begin(), v.end());
    });

} // namespace
