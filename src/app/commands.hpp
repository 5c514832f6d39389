// The `patchwork` commands. Each takes the arguments after its name, returns the exit status,
// and throws patchwork::Error (exit 1) or cli::UsageError (exit 2) on failure.
#pragma once

#include <string>
#include <vector>

namespace patchwork::cli {

struct Command {
    const char* name;
    const char* summary;
    const char* usage;  ///< full --help text
    int (*run)(const std::vector<std::string>& args);
};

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
