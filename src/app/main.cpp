// patchwork: the command-line tool. `patchwork help` lists the commands.
#include "cli/command_line.hpp"
#include "app/commands.hpp"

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
    {"tile", "build one tile and print its figures", "patchwork"},
    {"export", "write a region of tiles as OBJ/MTL, glTF or a 3D Tiles tileset", "patchwork-scene"},
    {"heightfield", "mesh a greyscale image as a flat-shaded heightfield OBJ", "patchwork"},
    {"mesh-image", "mesh a heightmap image to an error bound (compare with hmm)", "patchwork"},
    {"models", "write the procedural sheep, tree and cloud models as OBJ", "patchwork-scene"},
    {"bake", "generate a region into a tile cache (resumable, shardable)", "patchwork"},
    {"cache", "info, verify or merge tile caches", "patchwork"},
    {"bench", "measure per-tile throughput, per stage and against tile size", "patchwork"},
    {"render", "render the world to PNG: correctness views and path-traced images", "patchwork-scene"},
    {"serve", "serve the world over HTTP: 3D Tiles 1.1 and a web viewer", "patchwork-serve"},
};

void print_help() {
    std::printf("patchwork — an endless, stylized low-poly farmland world, one tile at a time\n\n"
                "usage: patchwork COMMAND [options]   (patchwork COMMAND --help for details)\n\ncommands:\n");
    for (const Command& c : kCommands) std::printf("  %-12s %s\n", c.name, c.summary);
    std::printf("\nEvery command but cache also takes the world options: --world FILE (TOML), --seed N and\n"
                "--set KEY=VALUE (repeatable); 'patchwork COMMAND --help' says more.\n");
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
    if (!own) exec_helper(*cmd, argv);
    const std::vector<std::string> args(argv + 2, argv + argc);
    try {
        return own_command(cmd->name)(args);
    } catch (const UsageError& e) {
        std::fprintf(stderr, "patchwork %s: %s\n%s(try 'patchwork %s --help')\n", cmd->name, e.what(), e.usage().c_str(), cmd->name);
        return 2;
    } catch (const std::exception& e) {
        std::fprintf(stderr, "patchwork %s: error: %s\n", cmd->name, e.what());
        return 1;
    }
}
