// The tile cache: bake throughput against plain generation (both with every thread), bytes per
// tile on disk, and read throughput (decoded tiles/s from a warm cache, one thread) against
// generating the same tiles on one thread.
#include "patchwork/bake.hpp"
#include "patchwork/region.hpp"
#include "patchwork/tile_codec.hpp"
#include "patchwork/tile_glb.hpp"
#include "tiles3d/implicit_tileset.hpp"

#include <benchmark/benchmark.h>

#include <filesystem>
#include <unistd.h>

using namespace patchwork;

namespace {

const TileRegion kRegion{0, 7, 0, 7};  // 64 tiles of the default world

// The square region of the default world with `side` tiles a side (the benchmarks' argument:
// 8 and 16, so that a bake's fixed cost, creating the file and its last checkpoint, shows
// apart from its cost per tile).
TileRegion region_of(benchmark::State& st) {
    const int64_t side = st.range(0);
    return {0, side - 1, 0, side - 1};
}

std::string temp_path(const char* name) {
    return (std::filesystem::temp_directory_path() / (std::string("patchwork-bench-") + std::to_string(::getpid()) + "-" + name)).string();
}

void remove_cache(const std::string& p) {
    for (const char* suffix : {"", "-wal", "-shm"}) std::filesystem::remove(p + suffix);
}

void BM_GenerateAllThreads(benchmark::State& st) {
    const std::vector<TileCoord> coords = region_of(st).coords();
    for (auto _ : st) benchmark::DoNotOptimize(build_tiles(WorldParams{}, coords, 0, {false, false}));
    st.counters["tiles/s"] = benchmark::Counter(static_cast<double>(st.iterations() * coords.size()), benchmark::Counter::kIsRate);
}
BENCHMARK(BM_GenerateAllThreads)->Arg(8)->Arg(16)->Unit(benchmark::kMillisecond)->UseRealTime();

// Bake into a fresh cache with `threads` workers (0: every core).
void bake_benchmark(benchmark::State& st, int threads) {
    const std::string path = temp_path("bake.db");
    uint64_t bytes = 0, tiles = 0;
    for (auto _ : st) {
        st.PauseTiming();
        remove_cache(path);
        st.ResumeTiming();
        BakeOptions o;
        o.region = region_of(st);
        o.threads = threads;
        tiles += bake(path, WorldParams{}, o).generated;
    }
    TileCache c = TileCache::open_existing(path, TileCache::Mode::ReadOnly);
    bytes = c.data_bytes();
    st.counters["tiles/s"] = benchmark::Counter(static_cast<double>(tiles), benchmark::Counter::kIsRate);
    st.counters["bytes/tile"] = static_cast<double>(bytes) / static_cast<double>(c.count());
    remove_cache(path);
}

void BM_BakeAllThreads(benchmark::State& st) { bake_benchmark(st, 0); }
BENCHMARK(BM_BakeAllThreads)->Arg(8)->Arg(16)->Unit(benchmark::kMillisecond)->UseRealTime();

// One worker (and the writer thread): the scaling of bake against BM_BakeAllThreads/16.
void BM_BakeOneThread(benchmark::State& st) { bake_benchmark(st, 1); }
BENCHMARK(BM_BakeOneThread)->Arg(16)->Unit(benchmark::kMillisecond)->UseRealTime();

// Plain generation on one thread over the same region: the scaling of generation against
// BM_GenerateAllThreads/16.
void BM_GenerateRegionOneThread(benchmark::State& st) {
    const std::vector<TileCoord> coords = region_of(st).coords();
    for (auto _ : st) benchmark::DoNotOptimize(build_tiles(WorldParams{}, coords, 1, {false, false}));
    st.counters["tiles/s"] = benchmark::Counter(static_cast<double>(st.iterations() * coords.size()), benchmark::Counter::kIsRate);
}
BENCHMARK(BM_GenerateRegionOneThread)->Arg(16)->Unit(benchmark::kMillisecond)->UseRealTime();

void BM_GenerateOneThread(benchmark::State& st) {
    const std::vector<TileCoord> coords = kRegion.coords();
    const Terrain terrain{WorldParams{}};
    size_t k = 0;
    for (auto _ : st) {
        BuildContext ctx;
        benchmark::DoNotOptimize(build_tile(terrain, coords[k++ % coords.size()], ctx, {false, false}));
    }
    st.counters["tiles/s"] = benchmark::Counter(static_cast<double>(k), benchmark::Counter::kIsRate);
}
BENCHMARK(BM_GenerateOneThread)->Unit(benchmark::kMillisecond);

// What bake adds to each tile on its worker: the compact encoding, zstd and the checksum, over
// the 16×16 region's tiles (farmland to mountains). Compare with BM_GenerateOneThread. The
// canonical size is given beside the compact one that zstd is fed.
void BM_EncodeOneThread(benchmark::State& st) {
    const TileRegion region{0, 15, 0, 15};
    const std::vector<Tile> tiles = build_tiles(WorldParams{}, region.coords(), 0, {false, false});
    size_t canonical = 0, raw = 0;
    for (const Tile& t : tiles) canonical += t.canonical_encoding().size(), raw += t.compact_encoding().size();
    size_t k = 0, encoded = 0;
    for (auto _ : st) {
        const std::vector<uint8_t> row = encode_tile(tiles[k++ % tiles.size()]);
        encoded += row.size();
    }
    st.counters["canonical bytes/tile"] = static_cast<double>(canonical) / static_cast<double>(tiles.size());
    st.counters["raw bytes/tile"] = static_cast<double>(raw) / static_cast<double>(tiles.size());
    st.counters["bytes/tile"] = static_cast<double>(encoded) / static_cast<double>(k);
}
BENCHMARK(BM_EncodeOneThread)->Unit(benchmark::kMillisecond);

// What serve adds to each tile it builds on request: the tile's binary glTF (tile_glb) as the
// tileset writes it (skirts; Arg 0 uncompressed floats, Arg 1 quantized and meshopt-compressed),
// over the same tiles, and (Arg 2, 3) over the mountains of the region -48:-17,-16:15 that
// bench/serve_bench.sh builds uncached. Compare with BM_GenerateOneThread and BM_EncodeOneThread.
void BM_TileGlbOneThread(benchmark::State& st) {
    const TileRegion region = st.range(0) >= 2 ? TileRegion{-48, -17, -16, 15} : TileRegion{0, 15, 0, 15};
    const std::vector<Tile> tiles = build_tiles(WorldParams{}, region.coords(), 0, {false, false});
    const Terrain terrain{WorldParams{}};
    const ImplicitTileset tileset(terrain, ImplicitTileset::kDefaultRootLevel);
    const TileCompression c = st.range(0) % 2 ? TileCompression::Meshopt : TileCompression::None;
    const TileGlbOptions o = tileset.content_options(0, c);
    size_t bytes = 0;
    for (const Tile& t : tiles) bytes += tile_glb(t, o).size();
    size_t k = 0;
    for (auto _ : st) benchmark::DoNotOptimize(tile_glb(tiles[k++ % tiles.size()], o));
    st.counters["bytes/tile"] = static_cast<double>(bytes) / static_cast<double>(tiles.size());
}
BENCHMARK(BM_TileGlbOneThread)->DenseRange(0, 3)->Unit(benchmark::kMillisecond);

// A tile as serve makes it on request: built, then its GLB (Arg as BM_TileGlbOneThread): what
// meshopt compression costs against the uncompressed form, whole.
void BM_ServedTileOneThread(benchmark::State& st) {
    const std::vector<TileCoord> coords = (st.range(0) >= 2 ? TileRegion{-48, -17, -16, 15} : TileRegion{0, 15, 0, 15}).coords();
    const Terrain terrain{WorldParams{}};
    const ImplicitTileset tileset(terrain, ImplicitTileset::kDefaultRootLevel);
    const TileGlbOptions o = tileset.content_options(0, st.range(0) % 2 ? TileCompression::Meshopt : TileCompression::None);
    size_t k = 0;
    for (auto _ : st) {
        BuildContext ctx;
        benchmark::DoNotOptimize(tile_glb(build_tile(terrain, coords[k++ % coords.size()], ctx), o));
    }
    st.counters["tiles/s"] = benchmark::Counter(static_cast<double>(k), benchmark::Counter::kIsRate);
}
BENCHMARK(BM_ServedTileOneThread)->DenseRange(0, 3)->Unit(benchmark::kMillisecond);

void BM_ReadDecodeOneThread(benchmark::State& st) {
    const std::string path = temp_path("read.db");
    remove_cache(path);
    BakeOptions o;
    o.region = kRegion;
    bake(path, WorldParams{}, o);
    TileCache c(path, WorldParams{}, TileCache::Mode::ReadOnly);
    const std::vector<TileCoord> coords = kRegion.coords();
    size_t k = 0;
    for (auto _ : st) benchmark::DoNotOptimize(decode_tile(*c.get(TileKey::level0(coords[k++ % coords.size()]))));
    st.counters["tiles/s"] = benchmark::Counter(static_cast<double>(k), benchmark::Counter::kIsRate);
    remove_cache(path);
}
BENCHMARK(BM_ReadDecodeOneThread)->Unit(benchmark::kMillisecond);

} // namespace
