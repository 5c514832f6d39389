// Tile pipeline benchmarks: each stage alone, the whole tile single-threaded, and tiles/s with
// all threads. Default world, 257×257 samples. Run: build/bench/patchwork_bench
#include "tile/adaptive_mesh.hpp"
#include "world/terrain_scratch.hpp"
#include "tile/terrain_stages.hpp"
#include "tile/border.hpp"
#include "patchwork/build_tile.hpp"
#include "tile/color_mapper.hpp"
#include "tile/height_grid.hpp"
#include "lod/lod_stitch.hpp"
#include "lod/lod_world.hpp"
#include "tile/mesh_error.hpp"
#include "tile/point_selection.hpp"
#include "patchwork/region.hpp"
#include "tile/scatter.hpp"
#include "tile/shade.hpp"
#include "tile/triangulate.hpp"
#include "tile/water.hpp"

#include "allocation_counter.hpp"

#include <benchmark/benchmark.h>

#include <algorithm>
#include <optional>
#include <set>
#include <thread>

using namespace patchwork;

namespace {

// A fixed, seeded set of tiles: lowland, hills, coast, mountains.
std::vector<TileCoord> bench_tiles() {
    std::vector<TileCoord> c;
    for (int64_t k = 0; k < 16; ++k) c.push_back({(k * 7) % 13 - 6, (k * 5) % 11 - 5});
    return c;
}

WorldParams paper_world() {
    WorldParams p;
    p.sampling.mode = SamplingMode::Paper;
    return p;
}

// A tile built as if no neighbour had been built before it on this thread: with a terrain of
// its own, made outside the timer (microseconds), the tile computes every coarser edge its sides
// need, where a benchmark cycling through a few tiles would otherwise find them all in the
// thread's cache of coarser edges (border.hpp) from the cycle before. BM_Region builds
// neighbours, and shows what that cache saves.
class TerrainPerTile {
public:
    explicit TerrainPerTile(const WorldParams& params) : params_(params) {}
    const Terrain& fresh(benchmark::State& st) {
        st.PauseTiming();
        terrain_.emplace(params_);
        st.ResumeTiming();
        return *terrain_;
    }

private:
    WorldParams params_;
    std::optional<Terrain> terrain_;
};

struct Staged {
    explicit Staged(WorldParams p = {}) : params(p), terrain(p), map(terrain) {}
    Staged(const Staged&) = delete;  // the aliases below refer to this object's own stages
    WorldParams params;
    Terrain terrain;
    FieldMap map;
    TerrainStages stages;
    // Aliases for the single-stage benchmarks.
    HeightGrid& grid = stages.grid;
    TileFields& fields = stages.fields;
    BorderPoints& border = stages.border;
    PointSet& points = stages.points;
    TileMesh& mesh = stages.mesh;
    TerrainScratch& ts = stages.terrain_scratch;
    SamplingScratch& ss = stages.sampling;
    BorderScratch& bs = stages.border_scratch;
    GreedyMeshResult& greedy = stages.greedy;
    GreedyMeshScratch& mesher = stages.mesher;
    FieldsScratch& fs = stages.fields_scratch;
    TileMesh water;
    WaterScratch ws;
    ScatterScratch scatter;
    BuildContext ctx;
    GreedyMeshOptions adaptive(int level = 0) const {
        GreedyMeshOptions o;
        o.max_error = terrain.mesh_max_error_m(level);
        o.max_triangles = static_cast<uint64_t>(params.sampling.max_triangles);
        return o;
    }
    void up_to_mesh(TileCoord coord, int level = 0) { stages.run(ctx, terrain, map, TileKey{level, coord.x, coord.z}); }
};

// Sets the benchmark's "allocs/iter" counter, when it goes out of scope, to the heap
// allocations this thread made per iteration since it was made (allocation_counter.hpp). Made
// just before the timed loop, it counts the first iteration's growth of reused buffers too.
class AllocationCounter {
public:
    explicit AllocationCounter(benchmark::State& st) : st_(st), start_(bench::allocations_on_this_thread()) {}
    AllocationCounter(const AllocationCounter&) = delete;
    AllocationCounter& operator=(const AllocationCounter&) = delete;
    ~AllocationCounter() {
        const double made = static_cast<double>(bench::allocations_on_this_thread() - start_);
        st_.counters["allocs/iter"] = made / static_cast<double>(std::max<benchmark::IterationCount>(st_.iterations(), 1));
    }

private:
    benchmark::State& st_;
    uint64_t start_;
};

void BM_StageHeights(benchmark::State& st) {
    Staged s;
    const auto tiles = bench_tiles();
    size_t k = 0;
    const AllocationCounter allocations(st);
    for (auto _ : st) sample_heights(s.ctx, s.terrain, TileKey::level0(tiles[k++ % tiles.size()]), s.ts, s.grid);
}
BENCHMARK(BM_StageHeights)->Unit(benchmark::kMillisecond);

// The heights stage of level-L tiles (a band-limited h every 2^L samples). Arg: the level.
void BM_StageHeightsLevel(benchmark::State& st) {
    Staged s;
    const auto tiles = bench_tiles();
    const int level = static_cast<int>(st.range(0));
    size_t k = 0;
    const AllocationCounter allocations(st);
    for (auto _ : st) {
        const TileCoord c = tiles[k++ % tiles.size()];
        sample_heights(s.ctx, s.terrain, TileKey{level, c.x, c.z}, s.ts, s.grid);
    }
}
BENCHMARK(BM_StageHeightsLevel)->Arg(0)->Arg(2)->Arg(4)->Arg(6)->Arg(8)->Unit(benchmark::kMillisecond);

void BM_StageFields(benchmark::State& st) {
    Staged s;
    s.up_to_mesh({1, 2});
    const AllocationCounter allocations(st);
    for (auto _ : st) build_tile_fields(s.ctx, s.map, s.grid, s.fs, s.fields);
    st.counters["segments"] = static_cast<double>(s.fields.segments.size());
}
BENCHMARK(BM_StageFields)->Unit(benchmark::kMillisecond);

void BM_StageBorder(benchmark::State& st) {
    Staged s;
    s.up_to_mesh({1, 2});
    const AllocationCounter allocations(st);
    for (auto _ : st) {
        s.bs.coarser_cache.clear();  // every coarser edge computed, as for a tile without neighbours
        select_border(s.ctx, s.terrain, s.map, s.grid, s.fields, s.bs, s.border);
    }
}
BENCHMARK(BM_StageBorder)->Unit(benchmark::kMillisecond);

// The adaptive mesh stage (the default) over the bench tiles: lowland to mountains.
void BM_StageMeshAdaptive(benchmark::State& st) {
    Staged s;
    const auto tiles = bench_tiles();
    std::vector<HeightGrid> grids(tiles.size());
    std::vector<BorderPoints> borders(tiles.size());
    std::vector<std::vector<GridSegment>> segments(tiles.size());
    for (size_t k = 0; k < tiles.size(); ++k) {
        s.up_to_mesh(tiles[k]);
        grids[k] = s.grid;
        borders[k] = s.border;
        segments[k] = s.fields.segments;
    }
    size_t k = 0, triangles = 0;
    const AllocationCounter allocations(st);
    for (auto _ : st) {
        const size_t i = k++ % tiles.size();
        mesh_adaptive(s.ctx, grids[i], borders[i], segments[i], s.adaptive(), s.mesher, s.greedy, s.mesh);
        triangles += s.mesh.triangle_count();
    }
    st.counters["triangles"] = static_cast<double>(triangles) / static_cast<double>(k);
}
BENCHMARK(BM_StageMeshAdaptive)->Unit(benchmark::kMillisecond);

// The paper sampler's two stages, on one lowland tile.
void BM_StagePointsPaper(benchmark::State& st) {
    Staged s(paper_world());
    s.up_to_mesh({1, 2});
    const AllocationCounter allocations(st);
    for (auto _ : st) select_interior_points(s.ctx, s.params, s.grid, s.ss, s.points);
}
BENCHMARK(BM_StagePointsPaper)->Unit(benchmark::kMillisecond);

void BM_StageMeshPaper(benchmark::State& st) {
    Staged s(paper_world());
    s.up_to_mesh({1, 2});
    const AllocationCounter allocations(st);
    for (auto _ : st) triangulate(s.ctx, s.grid, s.border, s.points, s.mesh, {}, nullptr, s.fields.segments);
    st.counters["triangles"] = static_cast<double>(s.mesh.triangle_count());
}
BENCHMARK(BM_StageMeshPaper)->Unit(benchmark::kMillisecond);

void BM_StageShade(benchmark::State& st) {
    Staged s;
    s.up_to_mesh({1, 2});
    const ColorMapper mapper = ColorMapper::for_world(s.params, s.terrain.height_range());
    const AllocationCounter allocations(st);
    for (auto _ : st) shade(s.ctx, mapper, s.mesh);
}
BENCHMARK(BM_StageShade)->Unit(benchmark::kMillisecond);

void BM_StageWater(benchmark::State& st) {
    Staged s;
    s.up_to_mesh({3, 5});  // a coastal tile
    const AllocationCounter allocations(st);
    for (auto _ : st) build_water(s.ctx, s.params, s.grid, s.ws, s.water);
}
BENCHMARK(BM_StageWater)->Unit(benchmark::kMillisecond);

void BM_StageScatter(benchmark::State& st) {
    Staged s;
    s.up_to_mesh({0, 0});  // farmland: hedgerows and sheep
    Instances objects;
    shade(s.ctx, ColorMapper::for_world(s.params, s.terrain.height_range()), s.mesh);
    const AllocationCounter allocations(st);
    for (auto _ : st) scatter(s.ctx, s.terrain, s.map, s.grid, s.fields, s.mesh, s.fs, s.scatter, objects);
    st.counters["objects"] = static_cast<double>(objects.items.size());
}
BENCHMARK(BM_StageScatter)->Unit(benchmark::kMillisecond);

void BM_StageFinishError(benchmark::State& st) {
    Staged s;
    s.up_to_mesh({1, 2});
    const AllocationCounter allocations(st);
    for (auto _ : st) benchmark::DoNotOptimize(measure_mesh_error(s.grid, s.mesh));
}
BENCHMARK(BM_StageFinishError)->Unit(benchmark::kMillisecond);

// The whole tile, single thread: docs/performance.md's per-tile figure. Arg 0: adaptive
// (default), 1: the paper sampler.
void BM_WholeTile(benchmark::State& st) {
    const WorldParams params = st.range(0) ? paper_world() : WorldParams{};
    TerrainPerTile terrains(params);
    const auto tiles = bench_tiles();
    size_t k = 0, triangles = 0, objects = 0, fields = 0;
    uint64_t allocations = 0;
    for (auto _ : st) {
        const Terrain& terrain = terrains.fresh(st);
        const uint64_t before = bench::allocations_on_this_thread();
        BuildContext ctx;
        const Tile t = build_tile(terrain, tiles[k++ % tiles.size()], ctx);
        allocations += bench::allocations_on_this_thread() - before;
        triangles += t.stats.triangles;
        objects += t.objects.items.size();
        fields += t.stats.fields;
    }
    // Counted from the first iteration on, so a thread's first tiles (its buffers growing) are
    // in the mean; the benchmark runs hundreds of tiles.
    st.counters["allocs/tile"] = static_cast<double>(allocations) / static_cast<double>(k);
    st.counters["triangles/tile"] = static_cast<double>(triangles) / static_cast<double>(k);
    st.counters["objects/tile"] = static_cast<double>(objects) / static_cast<double>(k);
    st.counters["fields/tile"] = static_cast<double>(fields) / static_cast<double>(k);
    st.counters["tiles/s"] = benchmark::Counter(static_cast<double>(k), benchmark::Counter::kIsRate);
}
BENCHMARK(BM_WholeTile)->Arg(0)->Arg(1)->Unit(benchmark::kMillisecond)->Repetitions(5)->ReportAggregatesOnly(true);

// A level-L tile (DESIGN.md §8) over the same bench tiles' positions at that level, single
// thread, as bake and the viewer build it (no error measurement). Arg: the level. Compare with
// BM_WholeTileLevel/0 in the same run.
void BM_WholeTileLevel(benchmark::State& st) {
    const WorldParams params;
    TerrainPerTile terrains(params);
    const int level = static_cast<int>(st.range(0));
    const auto tiles = bench_tiles();
    TileBuildOptions options;
    options.measure_error = false;
    size_t k = 0, triangles = 0;
    for (auto _ : st) {
        const Terrain& terrain = terrains.fresh(st);
        BuildContext ctx;
        const TileCoord c = tiles[k++ % tiles.size()];
        const Tile t = build_tile(terrain, TileKey{level, c.x, c.z}, ctx, options);
        triangles += t.stats.triangles;
    }
    st.counters["triangles/tile"] = static_cast<double>(triangles) / static_cast<double>(k);
}
BENCHMARK(BM_WholeTileLevel)->DenseRange(0, 8, 2)->Arg(12)->Unit(benchmark::kMillisecond);

// Level-0 tiles spread over 100 km × 100 km (sea, farmland, hills and mountains in the world's
// proportions), the fair reference for coarse tiles, which each span all of those.
void BM_WholeTileSpread(benchmark::State& st) {
    const WorldParams params;
    TerrainPerTile terrains(params);
    TileBuildOptions options;
    options.measure_error = false;
    std::vector<TileCoord> tiles;
    for (int64_t k = 0; k < 97; ++k) tiles.push_back({(k * 7919) % 401 - 200, (k * 104729) % 397 - 198});
    size_t k = 0, triangles = 0;
    for (auto _ : st) {
        const Terrain& terrain = terrains.fresh(st);
        BuildContext ctx;
        const Tile t = build_tile(terrain, tiles[k++ % tiles.size()], ctx, options);
        triangles += t.stats.triangles;
    }
    st.counters["triangles/tile"] = static_cast<double>(triangles) / static_cast<double>(k);
}
BENCHMARK(BM_WholeTileSpread)->Unit(benchmark::kMillisecond)->Iterations(291);

// The stitched drawing of the 300 m horizon view's cut: what export --view and the viewer do
// on top of building the tiles.
void BM_StitchHorizonCut(benchmark::State& st) {
    const WorldParams params;
    const Terrain terrain(params);
    LodView view;
    view.camera = {0.0, 300.0, 0.0};
    view.direction = {0.0, -0.01, -1.0};
    const LodCut cut = select_lod(view, lod_world(terrain));
    TileBuildOptions options;
    options.measure_error = false;
    const std::vector<TileKey> keys = cut.keys();
    const std::vector<Tile> tiles = build_tiles(params, keys, 0, options);
    std::vector<const Tile*> ptrs;
    for (const Tile& t : tiles) ptrs.push_back(&t);
    size_t triangles = 0;
    for (auto _ : st) {
        const std::vector<TileMesh> drawn = stitch_terrain(params, ptrs);
        triangles = 0;
        for (const TileMesh& m : drawn) triangles += m.triangle_count();
    }
    st.counters["tiles"] = static_cast<double>(tiles.size());
    st.counters["triangles"] = static_cast<double>(triangles);
}
BENCHMARK(BM_StitchHorizonCut)->Unit(benchmark::kMillisecond);

// Selecting that cut.
void BM_SelectHorizonCut(benchmark::State& st) {
    const Terrain terrain{WorldParams{}};
    LodView view;
    view.camera = {0.0, 300.0, 0.0};
    view.direction = {0.0, -0.01, -1.0};
    const LodWorld world = lod_world(terrain);
    LodCut cut = select_lod(view, world);
    for (auto _ : st) {
        view.camera.z -= 0.25;  // flying: each call sees the previous cut
        cut = select_lod(view, world, &cut);
    }
    std::set<int> levels;
    for (const LodTile& t : cut.tiles) levels.insert(t.key.level);
    st.counters["tiles"] = static_cast<double>(cut.tiles.size());
    st.counters["levels"] = static_cast<double>(levels.size());
}
BENCHMARK(BM_SelectHorizonCut)->Unit(benchmark::kMicrosecond);

// Tiles/s through build_tiles with 1 thread and with every core.
void BM_Region(benchmark::State& st) {
    const WorldParams params;
    const int threads = static_cast<int>(st.range(0));
    std::vector<TileCoord> coords;
    for (int64_t k = 0; k < 32; ++k) coords.push_back({k % 8, k / 8});
    size_t tiles = 0;
    for (auto _ : st) {
        benchmark::DoNotOptimize(build_tiles(params, coords, threads));
        tiles += coords.size();
    }
    st.counters["tiles/s"] = benchmark::Counter(static_cast<double>(tiles), benchmark::Counter::kIsRate);
}
BENCHMARK(BM_Region)->Arg(1)->Arg(static_cast<int>(std::thread::hardware_concurrency()))
    ->Unit(benchmark::kMillisecond)->UseRealTime();

} // namespace
