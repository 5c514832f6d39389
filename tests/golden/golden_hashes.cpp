// patchwork-golden: the content hashes of a fixed set of tiles (worlds, samplers, levels, tiles
// near the origin and at ±2^31), against the checked-in table tests/golden/tile_hashes.txt.
//
//   patchwork-golden                 prints the table of this build (generator version, then rows)
//   patchwork-golden --check FILE    compares with FILE's section for this generator version;
//                                    exit 1 naming every differing tile
//   patchwork-golden --update FILE   adds this version's section to FILE; refuses (exit 1) when
//                                    FILE already has one that differs: content changed, so
//                                    kGeneratorVersion must be bumped with it
//
// Links only the generator (world and tile libraries), so scripts/golden-arm64.sh can build it
// for arm64 and run it under qemu-user: our promise is the same bits on any CPU.
#include "patchwork/build_tile.hpp"
#include "patchwork/terrain.hpp"
#include "patchwork/world_params.hpp"

#include <cinttypes>
#include <cstdio>
#include <cstring>
#include <exception>
#include <fstream>
#include <map>
#include <sstream>
#include <string>
#include <vector>

namespace {

using namespace patchwork;

struct World {
    const char* name;
    std::vector<const char*> overrides;  ///< --set style key=value
};

// Each world exercises a different path: the default adaptive mesher, the paper's mixed sampler,
// its random-only sampler, and a small tile with another seed (fast, water and mountains).
const World kWorlds[] = {
    {"default", {}},
    {"paper", {"sampling.mode=paper"}},
    {"paper-random", {"sampling.mode=paper", "sampling.mix_threshold=0", "sampling.mix_importance=0", "sampling.mix_random=1"}},
    {"small", {"seed=7", "tile.samples=65", "tile.size_m=64"}},
};

// Tiles near the origin and at ±2^31 (in level-0 tiles; the same places at coarser levels).
const int64_t kPlaces[][2] = {{0, 0}, {-1, 2}, {5, -7}, {2147483647, 2147483647}, {-2147483648, -2147483648}, {2147483648, -2147483649}};
const int kLevels[] = {0, 1, 3, 6, 12};

std::string header() { return "generator " + std::to_string(kGeneratorVersion); }

std::vector<std::string> compute_rows() {
    std::vector<std::string> rows;
    for (const World& w : kWorlds) {
        WorldParams p;
        for (const char* o : w.overrides) apply_override(p, o);
        p.validate();
        const Terrain terrain(p);
        BuildContext ctx;
        TileBuildOptions opt;
        opt.measure_error = false;
        for (int level : kLevels)
            for (const auto& place : kPlaces) {
                // The level-L tile holding that level-0 tile.
                const TileKey key(level, TileKey::floor_shift(place[0], level), TileKey::floor_shift(place[1], level));
                if (level >= 6 && std::strcmp(w.name, "default") != 0) continue;  // coarse levels once
                char line[160];
                std::snprintf(line, sizeof line, "%s L%d %" PRId64 " %" PRId64 " %016" PRIx64, w.name, level, key.x, key.z,
                              build_tile(terrain, key, ctx, opt).content_hash());
                rows.push_back(line);
            }
    }
    return rows;
}

// The sections of a table file: "generator N" lines, each followed by its rows ('#' comments).
std::map<std::string, std::vector<std::string>> read_table(const std::string& path) {
    std::ifstream in(path);
    if (!in) throw std::runtime_error("cannot read '" + path + "'");
    std::map<std::string, std::vector<std::string>> sections;
    std::string line, current;
    while (std::getline(in, line)) {
        if (line.empty() || line[0] == '#') continue;
        if (line.rfind("generator ", 0) == 0) current = line, sections[current];
        else if (current.empty()) throw std::runtime_error("'" + path + "': a row before any 'generator N' line");
        else sections[current].push_back(line);
    }
    return sections;
}

int check(const std::string& path, const std::vector<std::string>& rows) {
    const auto sections = read_table(path);
    const auto it = sections.find(header());
    if (it == sections.end()) {
        std::fprintf(stderr, "golden: '%s' has no hashes for %s: run scripts/golden.sh --update\n", path.c_str(), header().c_str());
        return 1;
    }
    int bad = 0;
    std::map<std::string, std::string> want;
    for (const std::string& r : it->second) want[r.substr(0, r.rfind(' '))] = r.substr(r.rfind(' ') + 1);
    for (const std::string& r : rows) {
        const std::string key = r.substr(0, r.rfind(' ')), got = r.substr(r.rfind(' ') + 1);
        const auto w = want.find(key);
        if (w == want.end()) std::fprintf(stderr, "golden: %s: not in the table\n", key.c_str()), ++bad;
        else if (w->second != got) std::fprintf(stderr, "golden: %s: hash %s, the table says %s\n", key.c_str(), got.c_str(), w->second.c_str()), ++bad;
    }
    if (want.size() != rows.size()) std::fprintf(stderr, "golden: the table has %zu rows for %s, this build %zu\n", want.size(), header().c_str(), rows.size()), ++bad;
    if (bad) {
        std::fprintf(stderr, "golden: %d of %zu tiles differ from %s (%s): tile content changed without a generator version bump\n", bad,
                     rows.size(), path.c_str(), header().c_str());
        return 1;
    }
    std::printf("golden: all %zu tiles match %s (%s)\n", rows.size(), path.c_str(), header().c_str());
    return 0;
}

int update(const std::string& path, const std::vector<std::string>& rows) {
    const auto sections = read_table(path);
    if (const auto it = sections.find(header()); it != sections.end()) {
        if (it->second == rows) {
            std::printf("golden: %s already holds these %zu hashes\n", path.c_str(), rows.size());
            return 0;
        }
        std::fprintf(stderr,
                     "golden: tile content changed, but %s already has hashes for %s: bump kGeneratorVersion "
                     "(include/patchwork/world_params.hpp) with the change, then update\n",
                     path.c_str(), header().c_str());
        return 1;
    }
    std::ofstream out(path, std::ios::app);
    out << "\n" << header() << "\n";
    for (const std::string& r : rows) out << r << "\n";
    if (!out) throw std::runtime_error("cannot write '" + path + "'");
    std::printf("golden: added %zu hashes for %s to %s\n", rows.size(), header().c_str(), path.c_str());
    return 0;
}

} // namespace

int main(int argc, char** argv) {
    try {
        if (argc == 1) {
            std::printf("%s\n", header().c_str());
            for (const std::string& r : compute_rows()) std::printf("%s\n", r.c_str());
            return 0;
        }
        if (argc == 3 && !std::strcmp(argv[1], "--check")) return check(argv[2], compute_rows());
        if (argc == 3 && !std::strcmp(argv[1], "--update")) return update(argv[2], compute_rows());
        std::fprintf(stderr, "usage: patchwork-golden [--check FILE | --update FILE]\n");
        return 2;
    } catch (const std::exception& e) {
        std::fprintf(stderr, "golden: error: %s\n", e.what());
        return 1;
    }
}
