// The commands `patchwork` itself holds: those that need only the generator, the cache and the
// file writers (commands.hpp).
#include "app/commands.hpp"

namespace patchwork::cli {

const char* const kThisProgram = "patchwork";

CommandRun own_command(std::string_view name) {
    if (name == "tile") return run_tile;
    if (name == "heightfield") return run_heightfield;
    if (name == "mesh-image") return run_mesh_image;
    if (name == "bake") return run_bake;
    if (name == "cache") return run_cache;
    if (name == "bench") return run_bench;
    return nullptr;
}

} // namespace patchwork::cli
