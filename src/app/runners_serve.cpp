// The command patchwork-serve holds: the HTTP server.
// `patchwork serve` runs this executable in its place (commands.hpp).
#include "app/commands.hpp"

namespace patchwork::cli {

const char* const kThisProgram = "patchwork-serve";

CommandRun own_command(std::string_view name) {
    return name == "serve" ? run_serve : nullptr;
}

} // namespace patchwork::cli
