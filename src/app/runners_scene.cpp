// The commands patchwork-scene holds: those that need OpenVDB (the clouds) or Embree (the
// renderer). `patchwork` runs this executable in their place (commands.hpp).
#include "app/commands.hpp"
#include "cli/command_line.hpp"

namespace patchwork::cli {

const char* const kThisProgram = "patchwork-scene";

#ifndef PATCHWORK_WITH_RENDERER
int run_render(const std::vector<std::string>&) {
    throw UsageError("this build has no renderer (configured with PATCHWORK_BUILD_RENDERER=OFF)");
}
#endif

CommandRun own_command(std::string_view name) {
    if (name == "export") return run_export;
    if (name == "models") return run_models;
    if (name == "render") return run_render;
    return nullptr;
}

} // namespace patchwork::cli
