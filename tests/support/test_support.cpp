#include "support/test_support.hpp"


#include <array>
#include <atomic>
#include <cstdio>
#include <sys/wait.h>
#include <unistd.h>

namespace patchwork::test {

WorldParams small_world(int64_t seed) {
    WorldParams p;
    p.seed = seed;
    p.tile.size_m = 64.0;
    p.tile.samples = 65;
    p.biome.wavelength_m = 512.0;
    p.noise.wavelength_m = 256.0;
    p.sampling.density = 0.05;
    p.validate();
    return p;
}

TempDir::TempDir() {
    static std::atomic<int> counter{0};
    path_ = std::filesystem::temp_directory_path() /
            ("patchwork-test-" + std::to_string(::getpid()) + "-" + std::to_string(counter++));
    std::filesystem::remove_all(path_);
    std::filesystem::create_directories(path_);
}

TempDir::~TempDir() {
    std::error_code ec;
    std::filesystem::remove_all(path_, ec);
}

int run_patchwork(const std::string& args, std::string& output) {
    return run_command(std::string("'") + PATCHWORK_BINARY + "' " + args, output);
}

int run_command(const std::string& command, std::string& output) {
    const std::string cmd = command + " 2>&1";
    output.clear();
    FILE* pipe = ::popen(cmd.c_str(), "r");
    if (!pipe) return -1;
    std::array<char, 4096> buf;
    size_t n;
    while ((n = std::fread(buf.data(), 1, buf.size(), pipe)) > 0) output.append(buf.data(), n);
    const int status = ::pclose(pipe);
    return WIFEXITED(status) ? WEXITSTATUS(status) : -1;
}

} // namespace patchwork::test
