// tile_repeat LEVEL X Z COUNT: builds one tile of the default world COUNT times on one thread
// and prints the content hash of the last. For bench/tile_instructions.sh, which counts a warm
// build's instructions under cachegrind as the difference between two counts: a figure that
// does not drift with the machine's speed, for changes smaller than a shared VM's swings.
#include "patchwork/build_tile.hpp"

#include <charconv>
#include <cstdio>
#include <string_view>

using namespace patchwork;

namespace {

bool parse(const char* text, int64_t& out) {
    const std::string_view t(text);
    const auto r = std::from_chars(t.data(), t.data() + t.size(), out);
    return r.ec == std::errc() && r.ptr == t.data() + t.size();
}

} // namespace

int main(int argc, char** argv) {
    int64_t v[4] = {};
    if (argc != 5 || !parse(argv[1], v[0]) || !parse(argv[2], v[1]) || !parse(argv[3], v[2]) || !parse(argv[4], v[3]) ||
        v[0] < 0 || v[0] > kMaxLevel || v[3] < 1) {
        std::fprintf(stderr, "usage: tile_repeat LEVEL X Z COUNT (LEVEL 0..%d, COUNT >= 1; integers)\n", kMaxLevel);
        return 2;
    }
    try {
        const WorldParams params;
        const TileKey key{static_cast<int>(v[0]), v[1], v[2]};
        Tile tile;
        for (int64_t k = 0; k < v[3]; ++k) {
            // A terrain of its own for each build, so that each computes every coarser edge its
            // sides need (the thread's cache of them, border.hpp, would hand the later builds
            // those of the first); making one is a few thousand instructions.
            const Terrain terrain(params);
            BuildContext ctx;
            tile = build_tile(terrain, key, ctx);
        }
        // Once, after the builds: the count per build is the build's alone.
        std::printf("%016llx\n", static_cast<unsigned long long>(tile.content_hash()));
    } catch (const std::exception& e) {
        std::fprintf(stderr, "tile_repeat: %s\n", e.what());
        return 1;
    }
    return 0;
}
