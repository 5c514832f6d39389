#include "patchwork/border.hpp"

#include "patchwork/greedy_mesher.hpp"
#include "patchwork/hash.hpp"

#include <algorithm>
#include <cmath>

namespace patchwork {

void select_edge_samples(const WorldParams& params, std::span<const float> profile, int64_t start,
                         int64_t line, bool along_x, SamplingScratch& s, std::vector<int>& out) {
    const int n = static_cast<int>(profile.size());
    const int m = n - 2;  // samples strictly inside the edge
    out.clear();
    out.push_back(0);
    if (m > 0) {
        // The 1-D analogue of the interior's normal change: 1 - cos of the angle between the
        // two profile segments meeting at the sample.
        const double sp = params.sample_spacing_m();
        s.change.resize(static_cast<size_t>(m));
        s.key.resize(static_cast<size_t>(m));
        const uint64_t seed = static_cast<uint64_t>(params.seed);
        for (int k = 1; k <= m; ++k) {
            const double a = static_cast<double>(profile[k]) - profile[k - 1];
            const double b = static_cast<double>(profile[k + 1]) - profile[k];
            const double cosang = (sp * sp + a * b) / (std::sqrt(sp * sp + a * a) * std::sqrt(sp * sp + b * b));
            s.change[k - 1] = static_cast<float>(1.0 - cosang);
            s.key[k - 1] = hash_coords(seed, HashPurpose::EdgeSample, start + k, line, along_x ? 1 : 2);
        }
        // An edge gets the 1-D share of the area density: the mean vertex spacing of the
        // interior is 1/sqrt(density) samples, so the edge keeps its length times sqrt(density).
        const double want = static_cast<double>(n - 1) * std::sqrt(params.sampling.density) - 1.0;
        const size_t budget = want > 0.0 ? static_cast<size_t>(std::floor(want + 0.5)) : 0;
        paper_sample(s.change, s.key, budget, params.sampling, s);
        for (uint32_t k : s.chosen) out.push_back(static_cast<int>(k) + 1);
    }
    out.push_back(n - 1);
}

void select_border(BuildContext& ctx, const WorldParams& params, const HeightGrid& g, double max_error_m,
                   const TileFields& fields, SamplingScratch& s, BorderPoints& out) {
    ScopedStageTimer timer(ctx, Stage::Border);
    const int n = g.samples;
    std::vector<float> profile(static_cast<size_t>(n));
    std::vector<int> picks;
    out.chain.clear();
    const bool adaptive = params.sampling.mode == "adaptive";
    std::vector<int> piece;
    int side = 0;
    const auto select_edge_samples = [&](const std::vector<float>& prof, int64_t start, int64_t line, bool along_x,
                                         SamplingScratch& scratch, std::vector<int>& result) {
        const std::vector<FieldCrossing>& forced = fields.crossings[side++];
        if (!adaptive) {
            patchwork::select_edge_samples(params, prof, start, line, along_x, scratch, result);
            for (const FieldCrossing& x : forced) result.push_back(x.k);
            std::sort(result.begin(), result.end());
            result.erase(std::unique(result.begin(), result.end()), result.end());
            return;
        }
        // The 1-D greedy rule between consecutive forced points.
        result.assign(1, 0);
        int from = 0;
        const auto run_to = [&](int to) {
            if (to <= from) return;
            greedy_edge_samples(std::span<const float>(prof).subspan(from, to - from + 1), max_error_m, piece);
            for (size_t a = 1; a < piece.size(); ++a) result.push_back(from + piece[a]);
            from = to;
        };
        for (const FieldCrossing& x : forced) run_to(x.k);
        run_to(static_cast<int>(prof.size()) - 1);
    };

    // Bottom (j = 0), left to right.
    for (int k = 0; k < n; ++k) profile[k] = g.height(k, 0);
    select_edge_samples(profile, g.ix0, g.iz0, true, s, picks);
    for (size_t a = 0; a + 1 < picks.size(); ++a) out.chain.emplace_back(picks[a], 0);
    // Right (i = N-1), bottom to top.
    for (int k = 0; k < n; ++k) profile[k] = g.height(n - 1, k);
    select_edge_samples(profile, g.iz0, g.ix0 + (n - 1), false, s, picks);
    for (size_t a = 0; a + 1 < picks.size(); ++a) out.chain.emplace_back(n - 1, picks[a]);
    // Top (j = N-1), right to left.
    for (int k = 0; k < n; ++k) profile[k] = g.height(k, n - 1);
    select_edge_samples(profile, g.ix0, g.iz0 + (n - 1), true, s, picks);
    for (size_t a = picks.size() - 1; a > 0; --a) out.chain.emplace_back(picks[a], n - 1);
    // Left (i = 0), top to bottom.
    for (int k = 0; k < n; ++k) profile[k] = g.height(0, k);
    select_edge_samples(profile, g.iz0, g.ix0, false, s, picks);
    for (size_t a = picks.size() - 1; a > 0; --a) out.chain.emplace_back(0, picks[a]);
}

} // namespace patchwork
