#include "tile/point_selection.hpp"

#include "patchwork/hash.hpp"

#include <glm/geometric.hpp>

#include <algorithm>
#include <cmath>

namespace patchwork {

namespace {

// Takes the `count` best candidates of `order` by `better` (a strict total order, so the
// result does not depend on the algorithm's internals), marks them taken.
template <class Better>
size_t take_best(std::vector<uint32_t>& order, size_t count, Better better, SamplingScratch& s) {
    count = std::min(count, order.size());
    if (count == 0) return 0;
    if (count < order.size()) std::nth_element(order.begin(), order.begin() + count, order.end(), better);
    for (size_t k = 0; k < count; ++k) {
        s.taken[order[k]] = 1;
        s.chosen.push_back(order[k]);
    }
    return count;
}

} // namespace

void paper_sample(std::span<const float> change, std::span<const uint64_t> key, size_t budget,
                  const WorldParams::Sampling& sp, SamplingScratch& s) {
    const size_t n = change.size();
    s.chosen.clear();
    s.taken.assign(n, 0);
    budget = std::min(budget, n);
    const double mix_sum = sp.mix_threshold + sp.mix_importance + sp.mix_random;
    const auto share = [&](double w) { return static_cast<size_t>(std::floor(static_cast<double>(budget) * w / mix_sum + 0.5)); };
    const size_t want_threshold = share(sp.mix_threshold);
    const size_t want_random = std::min(share(sp.mix_random), budget - std::min(budget, want_threshold));
    const size_t want_importance = budget - std::min(budget, want_threshold + want_random);
    const float threshold = static_cast<float>(sp.threshold);

    // Threshold sampling: largest change first, ties by index.
    s.order.clear();
    for (uint32_t k = 0; k < n; ++k)
        if (change[k] > threshold) s.order.push_back(k);
    const size_t got_threshold = take_best(s.order, want_threshold, [&](uint32_t a, uint32_t b) {
        return change[a] != change[b] ? change[a] > change[b] : a < b;
    }, s);

    // Importance sampling: random among the low-change samples; it inherits threshold
    // sampling's unfilled share.
    const auto by_key = [&](uint32_t a, uint32_t b) { return key[a] != key[b] ? key[a] < key[b] : a < b; };
    s.order.clear();
    for (uint32_t k = 0; k < n; ++k)
        if (!(change[k] > threshold)) s.order.push_back(k);
    const size_t got_importance = take_best(s.order, want_importance + (want_threshold - got_threshold), by_key, s);

    // Random sampling: random among everything not yet taken, filling the rest of the budget.
    s.order.clear();
    for (uint32_t k = 0; k < n; ++k)
        if (!s.taken[k]) s.order.push_back(k);
    take_best(s.order, budget - got_threshold - got_importance, by_key, s);

    std::sort(s.chosen.begin(), s.chosen.end());
}

void select_interior_points(BuildContext& ctx, const WorldParams& params, const HeightGrid& g,
                            SamplingScratch& s, PointSet& out) {
    ScopedStageTimer timer(ctx, Stage::Points);
    const int n = g.samples;
    const int m = n - 2;  // interior samples per row
    out.samples.clear();
    if (m <= 0) return;
    const size_t count = static_cast<size_t>(m) * m;
    s.change.resize(count);
    s.key.resize(count);
    const uint64_t seed = static_cast<uint64_t>(params.seed);
    for (int j = 1; j <= m; ++j)
        for (int i = 1; i <= m; ++i) {
            const glm::vec3& c = g.normal(i, j);
            const float d = std::min(std::min(glm::dot(c, g.normal(i - 1, j)), glm::dot(c, g.normal(i + 1, j))),
                                     std::min(glm::dot(c, g.normal(i, j - 1)), glm::dot(c, g.normal(i, j + 1))));
            const size_t k = static_cast<size_t>(j - 1) * m + (i - 1);
            s.change[k] = 1.0f - d;
            s.key[k] = hash_coords(seed, HashPurpose::InteriorSample, g.ix0 + i * g.step, g.iz0 + j * g.step, g.key.level);
        }
    const size_t budget = static_cast<size_t>(std::floor(params.sampling.density * static_cast<double>(count) + 0.5));
    paper_sample(s.change, s.key, budget, params.sampling, s);
    out.samples.reserve(s.chosen.size());
    for (uint32_t k : s.chosen)  // ascending k is (j, i) order
        out.samples.emplace_back(static_cast<int>(k % m) + 1, static_cast<int>(k / m) + 1);
}

} // namespace patchwork
