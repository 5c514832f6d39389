// embed: builds the level-0 tiles with x, z in [-2, 2] of the default world (or of the world
// file given as the first argument) and prints one line per tile,
//
//   <level> <x> <z> <content hash, 16 hex digits>
//
// then the height and biome weights at a few points in metres,
//
//   height <x m> <z m> <metres> water <w> hills <h> mountains <m>
//
// and the heights of a 4 × 4 block of samples from the batch call (height_grid),
//
//   height grid <16 metres, row by row>
//
// and the time the builds took on stderr. The hashes equal `patchwork tile --x X --z Z`'s, and
// every line is the same whatever compiler and flags built this program.
#include <patchwork/patchwork.hpp>

#include <chrono>
#include <cstdio>
#include <exception>
#include <utility>

int main(int argc, char** argv) {
    try {
        const patchwork::WorldParams params =
            argc > 1 ? patchwork::load_world_file(argv[1]) : patchwork::WorldParams{};
        params.validate();
        const patchwork::Terrain terrain(params);  // shared by every build; thread-safe
        patchwork::BuildContext ctx;               // one per thread
        patchwork::TileBuildOptions options;
        options.measure_error = false;             // figures nobody reads here

        const auto start = std::chrono::steady_clock::now();
        int tiles = 0;
        for (int64_t z = -2; z <= 2; ++z)
            for (int64_t x = -2; x <= 2; ++x) {
                const patchwork::TileKey key{0, x, z};
                const patchwork::Tile tile = patchwork::build_tile(terrain, key, ctx, options);
                std::printf("%d %lld %lld %s\n", key.level, static_cast<long long>(key.x),
                            static_cast<long long>(key.z), patchwork::hash_hex(tile.content_hash()).c_str());
                ++tiles;
            }
        const double ms = std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - start).count();
        // The ground at a point, in metres, and what the world is there.
        for (const auto& [x, z] : {std::pair{0.0, 0.0}, {1234.5, -678.25}, {-20000.0, 35000.0}, {1e9 + 0.5, -3e9}}) {
            const patchwork::Terrain::BiomeWeights w = terrain.biome_at_m(x, z);
            std::printf("height %.17g %.17g %.17g water %.17g hills %.17g mountains %.17g\n", x, z, terrain.height_at_m(x, z), w.water,
                        w.hills, w.mountains);
        }
        // Many heights at once: the batch call with a scratch of the caller's own, reused.
        patchwork::TerrainScratch scratch;
        float block[16];
        terrain.height_grid(-2, 5, 4, 4, block, scratch);
        std::printf("height grid");
        for (float h : block) std::printf(" %.9g", h);
        std::printf("\n");
        std::fprintf(stderr, "embed: %d tiles in %.1f ms (%.2f ms a tile)\n", tiles, ms, ms / tiles);
        return 0;
    } catch (const std::exception& e) {
        std::fprintf(stderr, "embed: error: %s\n", e.what());
        return 1;
    }
}
