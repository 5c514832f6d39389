// patchwork bench: per-tile throughput of the pipeline, per stage, single- and multi-threaded,
// and the paper's graph of generation time against the area of a tile.
#include "cli/option_values.hpp"

#include "core/simd_level.hpp"
#include "app/commands.hpp"
#include "cli/progress_bar.hpp"
#include "cli/run_stats.hpp"

#include "patchwork/atomic_file.hpp"
#include "patchwork/build_tile.hpp"
#include "patchwork/region.hpp"

#include <algorithm>
#include <chrono>
#include <cinttypes>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <numeric>
#include <thread>
#include <unistd.h>

namespace patchwork::cli {

namespace {

using Clock = std::chrono::steady_clock;

// A fixed, seeded set of tiles from lowland to mountains (the same as the Google benchmarks').
std::vector<TileCoord> bench_tiles(size_t n) {
    std::vector<TileCoord> c;
    for (int64_t k = 0; k < static_cast<int64_t>(n); ++k) c.push_back({(k * 7) % 13 - 6, (k * 5) % 11 - 5});
    return c;
}

struct Row {
    std::string section, name;
    double value;
    std::string unit;
};

// The bench's progress: one step per tile build, named by the phase it belongs to.
class BenchProgress {
public:
    explicit BenchProgress(size_t total) : total_(total), bar_("bench", options()) {}
    void step(const char* what) { bar_.update(++done_, total_, what); }

private:
    static ProgressBar::Options options() {
        ProgressBar::Options o;
        o.unit = "tile builds";
        o.delay_s = 2.0;  // a quick bench stays quiet
        return o;
    }
    size_t total_, done_ = 0;
    ProgressBar bar_;
};

// The single-thread pass's figures: every stage's and every tile's time, and the slowest tile.
struct SingleThread {
    std::vector<std::vector<double>> stage = std::vector<std::vector<double>>(kStageCount);
    std::vector<double> whole;  // each tile's ms, in the set's order
    double triangles = 0, objects = 0;
    struct Slowest {  // what the p95 is made of
        double ms = -1.0;
        TileKey key;
        uint64_t triangles = 0;
        double stage_ms[kStageCount] = {};
    } slowest;
};

// The first tile of the process pays for fresh memory, thread-local scratch and the allocator's
// first blocks: what `patchwork tile` and a streamer that just started see. It is reported beside
// the warm figures and not counted in them. Like with like: the same tile built again right
// after is its warm time. Not the set's first tile: that is (-6, -5), a mountain tile with ten
// times the median's triangles, whose warm time would hide the cold extra (2.0x against
// 2.2-3.6x for ordinary tiles); the second, (1, 0), has a side on the origin's lattice line,
// which every coarser level shares; the third is ordinary. Returns {cold, rebuilt} ms.
std::pair<double, double> first_tile_ms(const WorldParams& params, TileKey key) {
    double ms[2];
    for (double& m : ms) {
        // Each build with a terrain of its own, as every tile of the set (below).
        const Terrain own(params);
        BuildContext ctx;
        const auto t0 = Clock::now();
        build_tile(own, key, ctx);
        m = std::chrono::duration<double, std::milli>(Clock::now() - t0).count();
    }
    return {ms[0], ms[1]};
}

// Single thread, one tile at a time, with stage timers. Each tile gets a terrain of its own
// (made outside the timer, microseconds): the set's tiles are samples of the world, each timed as
// a tile whose neighbours were not built before it on this thread, so it computes every coarser
// edge its sides need (the set holds neighbours around the origin, which would otherwise share
// theirs; the region and bake figures show what sharing saves).
SingleThread single_thread_pass(const WorldParams& params, const std::vector<TileKey>& coords, BenchProgress& progress) {
    SingleThread r;
    for (TileKey c : coords) {
        const Terrain own(params);
        BuildContext ctx;
        ctx.timing = true;
        const auto t0 = Clock::now();
        const Tile t = build_tile(own, c, ctx);
        r.whole.push_back(std::chrono::duration<double, std::milli>(Clock::now() - t0).count());
        if (r.whole.back() > r.slowest.ms) {
            r.slowest.ms = r.whole.back(), r.slowest.key = c, r.slowest.triangles = t.stats.triangles;
            for (int s = 0; s < kStageCount; ++s) r.slowest.stage_ms[s] = ctx.stage_ms[s];
        }
        for (int s = 0; s < kStageCount; ++s) r.stage[s].push_back(ctx.stage_ms[s]);
        r.triangles += t.stats.triangles;
        r.objects += static_cast<double>(t.objects.items.size());
        progress.step("single thread");
    }
    return r;
}

void report_single_thread(const SingleThread& r, const std::vector<TileKey>& coords, TileKey cold_key, std::pair<double, double> cold,
                          std::vector<Row>& rows) {
    double stage_total = 0;
    for (int s = 0; s < kStageCount; ++s) stage_total += median(r.stage[s]);
    std::printf("%-10s %10s %7s\n", "stage", "median ms", "share");
    for (int s = 0; s < kStageCount; ++s) {
        const double m = median(r.stage[s]);
        std::printf("%-10s %10.3f %6.1f%%\n", stage_name(static_cast<Stage>(s)), m, stage_total > 0 ? 100.0 * m / stage_total : 0.0);
        rows.push_back({"stage", stage_name(static_cast<Stage>(s)), m, "ms"});
    }
    const auto& [cold_ms, rebuilt_ms] = cold;
    std::printf("%-10s %10.3f (p95 %.3f)\n", "tile", median(r.whole), percentile(r.whole, 0.95));
    std::printf("%-10s %10.3f (%s, %" PRIu64 " triangles:", "slowest", r.slowest.ms, describe(r.slowest.key).c_str(), r.slowest.triangles);
    for (int s = 0; s < kStageCount; ++s)
        if (r.slowest.stage_ms[s] >= 0.05) std::printf(" %s %.2f", stage_name(static_cast<Stage>(s)), r.slowest.stage_ms[s]);
    std::printf(" ms)\n");
    std::printf("%-10s %10.3f (the process's first tile, %s; built again: %.3f ms, so %.2fx; %.2fx the warm median)\n\n", "cold",
                cold_ms, describe(cold_key).c_str(), rebuilt_ms, cold_ms / rebuilt_ms, cold_ms / median(r.whole));
    rows.push_back({"tile", "median", median(r.whole), "ms"});
    rows.push_back({"tile", "p95", percentile(r.whole, 0.95), "ms"});
    rows.push_back({"tile", "slowest", r.slowest.ms, "ms"});
    rows.push_back({"tile", "first_cold", cold_ms, "ms"});
    rows.push_back({"tile", "first_rebuilt_warm", rebuilt_ms, "ms"});
    rows.push_back({"tile", "first_cold_over_warm_median", cold_ms / median(r.whole), "ratio"});
    // Every tile's time, to see what the p95 is made of; named "L<level> <x> <z>" (the CSV has
    // no quoting, so no commas).
    for (size_t k = 0; k < coords.size(); ++k)
        rows.push_back({"tile_ms", "L" + std::to_string(coords[k].level) + " " + std::to_string(coords[k].x) + " " + std::to_string(coords[k].z),
                        r.whole[k], "ms"});
}

// All threads. Like with like: the single-thread figure is warm (this thread built the cold tile
// first), so the workers get a pass of their own first; their first tiles pay for fresh buffers
// and the arena's start, a cold tile's cost each (reported beside).
void all_threads_pass(const WorldParams& params, const std::vector<TileKey>& coords, const SingleThread& single_pass,
                      BenchProgress& progress, std::vector<Row>& rows) {
    const size_t n = coords.size();
    double cold_all = 0.0, all = 0.0;
    for (double* rate : {&cold_all, &all}) {
        const auto t0 = Clock::now();
        const std::vector<Tile> tiles = build_tiles(params, coords, 0);
        *rate = static_cast<double>(n) / std::chrono::duration<double>(Clock::now() - t0).count();
    }
    for (size_t k = 0; k < 2 * n; ++k) progress.step("all threads");
    const double single = 1000.0 * static_cast<double>(n) / std::accumulate(single_pass.whole.begin(), single_pass.whole.end(), 0.0);
    const unsigned cores = std::max(1u, std::thread::hardware_concurrency());
    std::printf("tiles/s     %.1f single thread, %.1f with %u threads (speed-up %.2fx, parallel efficiency %.0f%%; "
                "the threads' first pass %.1f)\n",
                single, all, cores, all / single, 100.0 * all / single / cores, cold_all);
    std::printf("per tile    %.0f triangles, %.0f objects\n", single_pass.triangles / static_cast<double>(n),
                single_pass.objects / static_cast<double>(n));
    rows.push_back({"throughput", "single_thread", single, "tiles/s"});
    rows.push_back({"throughput", "all_threads", all, "tiles/s"});
    rows.push_back({"throughput", "all_threads_first_pass", cold_all, "tiles/s"});
    rows.push_back({"throughput", "threads", static_cast<double>(cores), "threads"});
    rows.push_back({"throughput", "parallel_efficiency", all / single / cores, "fraction"});
    rows.push_back({"tile", "triangles", single_pass.triangles / static_cast<double>(n), "triangles"});
    rows.push_back({"tile", "objects", single_pass.objects / static_cast<double>(n), "objects"});
}

// The paper's graph: time against the area of a tile, at 1 m spacing, and the exponent of its
// growth by least squares on log time against log area (1 for linear growth). Returns the
// points (area m², median ms).
std::vector<std::pair<double, double>> size_sweep(const WorldParams& params, const std::vector<TileKey>& coords,
                                                  const std::vector<size_t>& sizes, bool quick, BenchProgress& progress,
                                                  std::vector<Row>& rows) {
    std::vector<std::pair<double, double>> sweep;
    std::printf("\n%-8s %10s %12s %10s\n", "samples", "tile m", "area m^2", "median ms");
    for (size_t samples : sizes) {
        WorldParams p = params;
        p.tile.samples = static_cast<int64_t>(samples);
        p.tile.size_m = static_cast<double>(samples - 1);
        p.validate();
        const Terrain t(p);
        std::vector<double> ms;
        const size_t count = std::max<size_t>(3, std::min<size_t>(coords.size(), (quick ? 200000 : 2000000) / (samples * samples) + 1));
        for (size_t k = 0; k < count; ++k) {
            BuildContext ctx;
            const auto a = Clock::now();
            build_tile(t, coords[k % coords.size()], ctx);
            ms.push_back(std::chrono::duration<double, std::milli>(Clock::now() - a).count());
        }
        const double area = p.tile.size_m * p.tile.size_m;
        sweep.emplace_back(area, median(ms));
        std::printf("%-8zu %10.0f %12.0f %10.3f\n", samples, p.tile.size_m, area, median(ms));
        rows.push_back({"sizes", std::to_string(samples), median(ms), "ms"});
        progress.step("size sweep");
    }
    double sx = 0, sy = 0, sxx = 0, sxy = 0;
    for (const auto& [a, ms] : sweep) {
        const double x = std::log(a), y = std::log(ms);
        sx += x, sy += y, sxx += x * x, sxy += x * y;
    }
    const double m = static_cast<double>(sweep.size());
    const double slope = (m * sxy - sx * sy) / (m * sxx - sx * sx);
    std::printf("growth      time ~ area^%.2f (%s)\n", slope, std::abs(slope - 1.0) < 0.15 ? "linear" : slope < 1.0 ? "sub-linear" : "super-linear");
    rows.push_back({"sizes", "exponent", slope, "1 = linear"});
    return sweep;
}

void write_csv(const std::string& path, const std::vector<Row>& rows) {
    AtomicFile f(path);
    f.stream() << "section,name,value,unit\n";
    for (const Row& r : rows) f.stream() << r.section << ',' << r.name << ',' << r.value << ',' << r.unit << '\n';
    f.commit();
    std::printf("wrote %s\n", path.c_str());
}

// gnuplot draws the size sweep (the paper's graph) and the per-stage breakdown.
void write_plot(const std::string& path, const std::vector<std::pair<double, double>>& sweep, const SingleThread& single) {
    const std::filesystem::path dir = std::filesystem::temp_directory_path() / ("patchwork-plot-" + std::to_string(::getpid()));
    std::filesystem::create_directories(dir);
    {
        std::ofstream s(dir / "sizes.dat"), st(dir / "stages.dat"), g(dir / "plot.gp");
        for (const auto& [a, ms] : sweep) s << a << ' ' << ms << '\n';
        for (int k = 0; k < kStageCount; ++k) st << stage_name(static_cast<Stage>(k)) << ' ' << median(single.stage[k]) << '\n';
        g << "set terminal pngcairo size 1200,500 font 'sans,10'\nset output '" << path << ".tmp.png'\nset multiplot layout 1,2\n"
          << "set title 'Generation time against tile area'\nset xlabel 'tile area (m^2)'\nset ylabel 'median ms per tile'\nset grid\n";
        if (sweep.empty()) g << "set label 1 'run with --sizes for the sweep' at graph 0.2,0.5\nplot [0:1][0:1] NaN notitle\n";
        else g << "plot '" << (dir / "sizes.dat").string() << "' using 1:2 with linespoints lw 2 pt 7 title 'median'\n";
        g << "set title 'Per-stage median (ms)'\nset xlabel ''\nset ylabel 'ms'\nset style fill solid 0.7\nset boxwidth 0.7\n"
          << "set xtics rotate by -30\nplot '" << (dir / "stages.dat").string() << "' using 0:2:xtic(1) with boxes notitle\nunset multiplot\n";
    }
    const std::string cmd = "gnuplot '" + (dir / "plot.gp").string() + "' 2>&1";
    const int rc = std::system(cmd.c_str());
    std::filesystem::remove_all(dir);
    if (rc != 0) throw Error("gnuplot failed drawing '" + path + "' (is gnuplot installed? scripts/setup.sh installs gnuplot-nox)");
    std::filesystem::rename(path + ".tmp.png", path);
    std::printf("wrote %s\n", path.c_str());
}

} // namespace

int run_bench(const std::vector<std::string>& argv) {
    CommandLine cl("patchwork", "bench",
                   "Builds a fixed, seeded set of tiles and prints the median time of each stage and its share, the\n"
                   "whole tile's median and p95, tiles/s on one thread and on all (parallel efficiency), triangles and\n"
                   "objects per tile, and peak memory.\n");
    bool quick = false, sweep_sizes = false;
    std::string csv, plot;
    size_t n = 0;
    int level = 0;
    cl.flag("quick", quick, "8 tiles instead of 32, and a smaller sweep");
    cl.flag("sizes", sweep_sizes,
            "sweep samples per tile edge (65..1025 at 1 m spacing; 33..129 with --quick) and fit the growth of time with area "
            "(the paper's graph)");
    cl.integer("tiles", n, 1, 100000, "N", "how many tiles").default_text("32, or 8 with --quick");
    // --level L: the same tile positions, in level-L tiles (DESIGN.md §8).
    cl.integer("level", level, 0, kMaxLevel, "L", "the same positions in level-L tiles");
    cl.value("csv", csv, [](const std::string& t) { return check_output_file("csv", t), t; }, "FILE", "write every figure as CSV, each tile's time too");
    cl.value("plot", plot, [](const std::string& t) { return check_output_file("plot", t), t; }, "FILE.png",
             "draw the sweep and the stage breakdown with gnuplot");
    cl.add_world_options();
    if (!cl.parse(argv)) return 0;
    const WorldParams params = cl.world();
    if (!cl.given("tiles")) n = quick ? 8 : 32;
    std::vector<TileKey> coords;
    for (TileCoord c : bench_tiles(n)) coords.push_back({level, c.x, c.z});
    std::vector<Row> rows;
    const std::vector<size_t> sizes = quick ? std::vector<size_t>{33, 65, 129} : std::vector<size_t>{65, 129, 257, 513, 1025};
    BenchProgress progress(n * 3 + (sweep_sizes ? sizes.size() : 0));

    const TileKey cold_key = coords[std::min<size_t>(2, n - 1)];
    const std::pair<double, double> cold = first_tile_ms(params, cold_key);
    const SingleThread single = single_thread_pass(params, coords, progress);
    std::printf("patchwork bench: %zu level-%d tiles of world %016" PRIx64 ", %" PRId64 " samples per edge, %g m tiles; %s kernels\n\n",
                n, level, params_hash(params), params.tile.samples, params.tile.size_m * static_cast<double>(int64_t{1} << level),
                simd_level_name(simd_level()));
    report_single_thread(single, coords, cold_key, cold, rows);
    all_threads_pass(params, coords, single, progress, rows);
    std::vector<std::pair<double, double>> sweep;  // (area m², median ms)
    if (sweep_sizes) sweep = size_sweep(params, coords, sizes, quick, progress, rows);
    const double rss = peak_rss_mb();
    std::printf("memory      %.0f MB peak resident\n", rss);
    rows.push_back({"memory", "peak_rss", rss, "MB"});
    if (cl.given("csv")) write_csv(csv, rows);
    if (cl.given("plot")) write_plot(plot, sweep, single);
    return 0;
}

} // namespace patchwork::cli
