// The `patchwork` commands. Each takes the arguments after its name, returns the exit status,
// and throws patchwork::Error (exit 1) or cli::UsageError (exit 2) on failure.
//
// They are split over three executables so that a command loads only the shared libraries it
// needs (the dynamic loader's work is most of a short command's time): `patchwork` itself,
// patchwork-scene for the commands that need OpenVDB or Embree, and patchwork-serve for the HTTP
// server (its event loop, reader and worker threads). `patchwork` runs the helper in its place with the same
// arguments. main.cpp (the table of commands) is compiled into each; runners_*.cpp give each
// executable its name and its own commands.
#pragma once

#include <string>
#include <string_view>
#include <vector>

namespace patchwork::cli {

struct Command {
    const char* name;
    const char* summary;  ///< one line for `patchwork help`; the command's own --help comes from its declarations
    const char* program;  ///< the executable that holds it: patchwork, patchwork-scene or patchwork-serve
};

using CommandRun = int (*)(const std::vector<std::string>& args);

/// This executable's name (Command::program of its own commands).
extern const char* const kThisProgram;

/// This executable's implementation of one of its own commands.
CommandRun own_command(std::string_view name);

int run_tile(const std::vector<std::string>& args);
int run_export(const std::vector<std::string>& args);
int run_heightfield(const std::vector<std::string>& args);
int run_mesh_image(const std::vector<std::string>& args);
int run_models(const std::vector<std::string>& args);
int run_bake(const std::vector<std::string>& args);
int run_cache(const std::vector<std::string>& args);
int run_bench(const std::vector<std::string>& args);
int run_render(const std::vector<std::string>& args);
int run_serve(const std::vector<std::string>& args);


} // namespace patchwork::cli
