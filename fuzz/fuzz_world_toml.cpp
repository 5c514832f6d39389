// libFuzzer target: a world file (TOML) parsed and validated. Any text either gives valid world
// parameters or throws patchwork::Error.
#include "patchwork/error.hpp"
#include "patchwork/world_params.hpp"

#include <cstddef>
#include <cstdint>
#include <string_view>

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
    try {
        patchwork::WorldParams p = patchwork::parse_world_toml({reinterpret_cast<const char*>(data), size}, "fuzz.toml");
        p.validate();
        // A valid world round-trips through its canonical TOML with the same hash.
        const patchwork::WorldParams q = patchwork::parse_world_toml(patchwork::to_canonical_toml(p), "canonical.toml");
        if (patchwork::params_hash(p) != patchwork::params_hash(q)) __builtin_trap();
    } catch (const patchwork::Error&) {
    }
    return 0;
}
