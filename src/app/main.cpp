// patchwork: the command-line tool. `patchwork help` lists the commands.
#include "cli_args.hpp"
#include "commands.hpp"

#include <tbb/scalable_allocator.h>
#include <unistd.h>

#include <cerrno>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <exception>
#include <filesystem>

namespace patchwork::cli {

namespace {

const Command kCommands[] = {
    {"tile", "build one tile and print its figures",
     "usage: patchwork tile --x TX --z TZ [--level L] [--json] [world options]\n"
     "Builds tile (TX, TZ) of level L (default 0; 0..12: a level-L tile spans 2^L x 2^L\n"
     "level-0 tiles, TX and TZ in level-L tiles) and prints vertices, triangles, border\n"
     "vertices, the mesh's max and\n"
     "RMS vertical error against every grid sample (metres and fraction of the tile's height\n"
     "range), per-stage milliseconds and the content hash. --json prints one JSON object.\n",
     "patchwork"},
    {"export", "write a region of tiles as OBJ/MTL",
     "usage: patchwork export --region X0:X1,Z0:Z1 --out DIR [--format obj|gltf|3dtiles] [--per-tile]\n"
     "                        [--instancing gpu|nodes] [--quantize] [--levels A:B] [--root-level K]\n"
     "                        [--no-viewer]\n"
     "                        [--threads N] [world options]\n"
     "Writes the tiles X0..X1 × Z0..Z1 (inclusive) into DIR (created if missing), in metres\n"
     "relative to the region's minimum corner.\n"
     "  obj (default): heightfield.obj/.mtl and water.obj/.mtl (with --per-tile, one\n"
     "       tile_<x>_<z>.obj and water_<x>_<z>.obj per tile instead), scene.json with every\n"
     "       tree, sheep and cloud and the sun, and the models it names in models/.\n"
     "  gltf: one binary glTF 2.0 file, scene.glb: terrain, water, instanced models, clouds, sun.\n"
     "       --instancing gpu (default): trees and sheep through EXT_mesh_gpu_instancing (three.js,\n"
     "       CesiumJS, Babylon.js); nodes: one node per instance, for clients without it (Blender).\n"
     "       Meshes are indexed and ordered for the GPU's caches (meshoptimizer). --quantize:\n"
     "       KHR_mesh_quantization (smaller; terrain positions in steps of 1/65535 of the region).\n"
     "  3dtiles: the tileset 'patchwork serve' streams, as static files for any web server: the\n"
     "       tiles of levels A..B (--levels, default 0:0) overlapping the region, under a root of\n"
     "       2^K x 2^K level-0 tiles centred on the origin (--root-level K, 1..13, default 9):\n"
     "       tileset.json, subtrees/, tiles/ (one .glb per tile) and the web viewer (index.html;\n"
     "       not with --no-viewer). DIR must be new or empty; it appears complete or not at all.\n"
     "       At most 65536 tiles.\n"
     "--threads N: worker threads (default: one per core). At most 4096 tiles per export.\n"
     "\n"
     "usage: patchwork export --view X,Y,Z --look-at X,Y,Z [--fov DEG] [--size WxH]\n"
     "                        [--pixel-error PX] [--view-distance M] --per-tile --out DIR\n"
     "                        [--threads N] [world options]\n"
     "Writes the level-of-detail cut a camera at --view looking at --look-at selects (the same\n"
     "selection as the viewer: --fov default 60, --size default 1280x720, --pixel-error\n"
     "default 2, --view-distance default 30000 m), each tile exactly as drawn, stitched to its\n"
     "neighbours: tile_L<level>_<x>_<z>.obj, positions in metres with x and z relative to the\n"
     "camera's x and z, and selection.json with the camera and every {level, x, z, triangles}.\n",
     "patchwork-scene"},
    {"heightfield", "mesh a greyscale image as a flat-shaded heightfield OBJ",
     "usage: patchwork heightfield --image FILE.png --out DIR [--scale X,Y,Z]\n"
     "                             [--color terrain|height|normal]\n"
     "Reads an 8- or 16-bit PNG, maps pixel (x, y) of value v in [0, 1] to (x*X, v*Y, y*Z)\n"
     "metres (default scale 1,1,1), and writes DIR/heightfield.obj and heightfield.mtl:\n"
     "two flat-shaded triangles per pixel cell, coloured by --color (default terrain).\n",
     "patchwork"},
    {"mesh-image", "mesh a heightmap image to an error bound (compare with hmm)",
     "usage: patchwork mesh-image --image FILE.png [--max-error E] [--max-triangles N]\n"
     "                            [--out FILE.stl] [--json]\n"
     "Meshes a greyscale heightmap the way hmm does: heights are pixel/65535 (16-bit) or\n"
     "pixel/255 (8-bit), the error E (default 0.001) is in those units, and pixel (x, y)\n"
     "becomes the vertex (x, H-1-y, h). Greedy insertion (Garland & Heckbert) until every\n"
     "pixel is within E, or N triangles (default: unlimited). Prints triangles, vertices, the\n"
     "max and RMS error over every pixel (checked independently) and the meshing time;\n"
     "--out writes a binary STL, --json one JSON object with triangles, vertices, max_error,\n"
     "rms_error and mesh_ms.\n",
     "patchwork"},
    {"models", "write the procedural sheep, tree and cloud models as OBJ",
     "usage: patchwork models [--out DIR]\n"
     "Writes sheep, round_tree, conifer, hedgerow_tree and an example cloud as OBJ/MTL into DIR\n"
     "(default data-files/models). Metres, y up, the base at the origin.\n",
     "patchwork-scene"},
    {"bake", "generate a region into a tile cache (resumable, shardable)",
     "usage: patchwork bake --region X0:X1,Z0:Z1 --cache FILE [--levels A:B] [--threads N]\n"
     "                      [--shard K/N] [--force-new] [--quiet] [world options]\n"
     "Generates the tiles of the region (level-0 tiles; with --levels A:B, every level-A..B\n"
     "tile overlapping it, default 0:0) not yet in the cache (an SQLite file, created if\n"
     "missing), so a rerun resumes a killed bake. --shard K/N bakes only the K-th of N\n"
     "deterministic slices of the region (merge the N files with 'cache merge'). The region,\n"
     "levels and shard are recorded in the cache, so 'cache info', 'verify' and 'merge' can say\n"
     "what is missing. --threads N: worker threads (default: $SLURM_CPUS_PER_TASK under Slurm,\n"
     "else one per core). A cache made for other world parameters or another generator version\n"
     "is refused unless --force-new starts it afresh. Shows a progress bar on a terminal,\n"
     "periodic lines otherwise.\n",
     "patchwork"},
    {"cache", "info, verify or merge tile caches",
     "usage: patchwork cache info FILE\n"
     "       patchwork cache verify FILE [--regenerate]\n"
     "       patchwork cache merge [--require-complete] OUT IN...\n"
     "info: world, tile count, bytes per tile, bounds per level, and what each bake asked for\n"
     "with what is missing of it. verify: decodes every tile and checks its checksum (with\n"
     "--regenerate also compares it with a fresh build); lists each bad tile and each missing\n"
     "one, and exits 1 if there is one. merge: checks every tile of the IN caches and copies\n"
     "them into OUT in one transaction (a new OUT appears only when the merge succeeds); caches\n"
     "of different worlds or generator versions are refused. It reports what the merged bakes\n"
     "asked for and did not store (a shard that never ran, a cancelled task); with\n"
     "--require-complete that is an error (exit 1) and OUT is left as it was.\n",
     "patchwork"},
    {"bench", "measure per-tile throughput, per stage and against tile size",
     "usage: patchwork bench [--quick] [--sizes] [--tiles N] [--level L] [--csv FILE]\n"
     "                       [--plot FILE.png] [world options]\n"
     "Builds a fixed, seeded set of tiles (32, or 8 with --quick; --level L: the same positions\n"
     "in level-L tiles, default 0) and prints the median time\n"
     "of each stage and its share, the whole tile's median and p95, tiles/s on one thread and\n"
     "on all (parallel efficiency), triangles and objects per tile, and peak memory. --sizes\n"
     "sweeps samples per tile edge (65..1025 at 1 m spacing; 33..129 with --quick) and fits the\n"
     "growth of time with area (the paper's graph). --csv writes every figure; --plot draws the\n"
     "sweep and the stage breakdown with gnuplot.\n",
     "patchwork"},
    {"render", "render the world to PNG: correctness views and path-traced images",
     "usage: patchwork render --out FILE.png [--mode normal|height|flat|wire|fields|trees|sheep|\n"
     "                        final|pathtrace] [--size WxH] [--camera X,Y,Z --look-at X,Y,Z]\n"
     "                        [--above-ground] [--fov DEG] [--region X0:X1,Z0:Z1] [--spp N]\n"
     "                        [--bounces N] [--view-distance M] [--pixel-error PX]\n"
     "Renders the region (default -4:4,-4:4) headlessly on the CPU (Embree): grey by normal\n"
     "(steep dark), grey by height (high white), flat shading, the simplified mesh's wireframe,\n"
     "the field patchwork, trees or sheep highlighted, the final colours with sun shadows, or a\n"
     "path-traced image (--spp samples per pixel, default 16). Camera in metres from the region's\n"
     "minimum corner (--above-ground: their Y counts from the ground); by default a view across\n"
     "the region. Default size 960x540. With --camera and no --region, the world to the horizon:\n"
     "the level-of-detail cut for that camera (--view-distance default 30000 m, --pixel-error\n"
     "default 1), stitched as the viewer draws it, camera in world metres. The haze ends at the\n"
     "view distance (or the region's far corner).\n",
     "patchwork-scene"},
    {"serve", "serve the world over HTTP: 3D Tiles 1.1 and a web viewer",
     "usage: patchwork serve [--cache FILE] [--bind ADDR] [--port N] [--threads N] [--root-level K]\n"
     "                       [--queue N] [--connections N] [--memory-mb M] [--web-root DIR]\n"
     "                       [world options]\n"
     "Serves the world as an OGC 3D Tiles 1.1 tileset with implicit tiling (QUADTREE) for any 3D\n"
     "Tiles client (CesiumJS, three.js 3d-tiles-renderer, Cesium for Unreal/Unity), and a web\n"
     "viewer at /. Its first line is 'listening on http://ADDR:PORT/'. Routes: /tileset.json,\n"
     "/subtrees/{level}/{x}/{y}.subtree, /tiles/{level}/{x}/{y}.glb (binary glTF: terrain, water,\n"
     "trees and sheep; implicit level d is world level K-d) and the viewer's files.\n"
     "  --bind ADDR (default 127.0.0.1), --port N (default 8080; 0: any free port)\n"
     "  --root-level K: the root is 2^K x 2^K level-0 tiles centred on the origin (1..13,\n"
     "      default 9: 131 km across with 256 m tiles)\n"
     "  --threads N: tile generation threads (default: one per core)\n"
     "  --queue N: tiles waiting for generation, at most (default 128); past it: 503 + Retry-After\n"
     "  --connections N: connection threads (default 128; a keep-alive connection holds one)\n"
     "  --memory-mb M: recently served tiles kept in memory (default 256; 0: none)\n"
     "  --cache FILE: a tile cache (bake's) read first, and generated tiles written back to it\n"
     "  --web-root DIR: the viewer's files (default: the build's web-root/ directory)\n"
     "SIGINT or SIGTERM stops it cleanly: builds in progress finish and are written back.\n",
     "patchwork-serve"},
};

void print_help() {
    std::printf("patchwork — an endless, stylized low-poly farmland world, one tile at a time\n\n"
                "usage: patchwork COMMAND [options]   (patchwork COMMAND --help for details)\n\ncommands:\n");
    for (const Command& c : kCommands) std::printf("  %-12s %s\n", c.name, c.summary);
    std::printf("\n%s", kWorldOptionsHelp);
}

/// Runs the helper executable that holds `cmd` in this process's place, with the same argv. It
/// lies beside this executable (the build tree) or in ../libexec/patchwork (an install).
[[noreturn]] void exec_helper(const Command& cmd, char** argv) {
    std::error_code ec;
    std::filesystem::path self = std::filesystem::read_symlink("/proc/self/exe", ec);
    if (ec) self = std::filesystem::absolute(argv[0], ec);
    const std::filesystem::path dir = self.parent_path();
    const std::filesystem::path candidates[] = {dir / cmd.program, dir / ".." / "libexec" / "patchwork" / cmd.program};
    int err = ENOENT;
    for (const std::filesystem::path& p : candidates) {
        ::execv(p.c_str(), argv);
        if (errno != ENOENT) err = errno;
    }
    std::fprintf(stderr, "patchwork %s: error: cannot run %s (looked in %s and %s): %s\n", cmd.name,
                 cmd.program, candidates[0].parent_path().c_str(),
                 candidates[1].parent_path().lexically_normal().c_str(), std::strerror(err));
    std::exit(1);
}

} // namespace
} // namespace patchwork::cli

int main(int argc, char** argv) {
    using namespace patchwork::cli;
    // Fresh memory is slow to touch on a VM: 2 MB pages for oneTBB's allocator take a cold tile
    // from 16.5 to 12.2 ms (one fault per 2 MB instead of per 4 KB; measured with `tile`).
    scalable_allocation_mode(TBBMALLOC_USE_HUGE_PAGES, 1);
    if (argc < 2 || !std::strcmp(argv[1], "help") || !std::strcmp(argv[1], "--help") || !std::strcmp(argv[1], "-h")) {
        print_help();
        return argc < 2 ? 2 : 0;
    }
    const Command* cmd = nullptr;
    for (const Command& c : kCommands)
        if (!std::strcmp(c.name, argv[1])) cmd = &c;
    const bool own = cmd && !std::strcmp(cmd->program, kThisProgram);
    if (cmd && !own && std::strcmp(kThisProgram, "patchwork") != 0) cmd = nullptr;  // a helper runs only its own
    if (!cmd) {
        std::fprintf(stderr, "patchwork: unknown command '%s' (try 'patchwork help')\n", argv[1]);
        return 2;
    }
    std::vector<std::string> args(argv + 2, argv + argc);
    for (const std::string& a : args)
        if (a == "--help" || a == "-h") {
            std::printf("%s\n%s", cmd->usage, kWorldOptionsHelp);
            return 0;
        }
    if (!own) exec_helper(*cmd, argv);
    try {
        return own_command(cmd->name)(args);
    } catch (const UsageError& e) {
        std::fprintf(stderr, "patchwork %s: %s\n(try 'patchwork %s --help')\n", cmd->name, e.what(), cmd->name);
        return 2;
    } catch (const std::exception& e) {
        std::fprintf(stderr, "patchwork %s: error: %s\n", cmd->name, e.what());
        return 1;
    }
}
