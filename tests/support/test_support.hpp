// Helpers shared by the tests of every library: small worlds, temporary directories, every
// instruction set in turn, and running the patchwork binary (tests of the commands only).
#pragma once

#include "core/simd_level.hpp"
#include "patchwork/tile_coord.hpp"
#include "patchwork/world_params.hpp"

#include <filesystem>
#include <string>

namespace patchwork::test {

/// A small world (65 samples per 64 m tile) whose tiles build in well under a millisecond, with
/// mountains and water both present near the origin.
WorldParams small_world(int64_t seed = 7);

/// A fresh empty directory under the system temp dir, removed by the destructor.
class TempDir {
public:
    TempDir();
    ~TempDir();
    const std::filesystem::path& path() const { return path_; }

private:
    std::filesystem::path path_;
};

/// Runs a shell command; returns its exit status (-1 if it did not exit normally) and stores
/// stdout+stderr in `output`.
int run_command(const std::string& command, std::string& output);

/// Runs the patchwork binary with `args` (a shell-quoted string), as run_command.
int run_patchwork(const std::string& args, std::string& output);

/// Runs `check` once with each instruction set this CPU supports (simd_level.hpp), then goes
/// back to the one in use before. Wrap assertions in SCOPED_TRACE(simd_level_name(...)) to see
/// which level failed.
template <class Check>
void for_each_simd_level(Check check) {
    const SimdLevel before = simd_level();
    for (SimdLevel level : supported_simd_levels()) {
        set_simd_level(level);
        check(level);
    }
    set_simd_level(before);
}

} // namespace patchwork::test
