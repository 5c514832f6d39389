// Counter-based hashing: the only source of randomness in Patchwork (DESIGN.md §2).
//
// A random value is a pure function of (world seed, purpose, integer coordinates). Nothing here
// keeps state, so a value does not depend on what was drawn before, on the thread, or on the
// order tiles are built in. std::*_distribution is never used: its output differs between
// standard libraries.
#pragma once

#include <cstddef>
#include <cstdint>
#include <string>

namespace patchwork {

/// What a hash is for. Each purpose gets its own stream, so adding a new use of randomness
/// never changes the values an existing one sees. Values are part of the generator version:
/// never renumber them.
enum class HashPurpose : uint64_t {
    DetailGradient = 1,   ///< lattice gradients of the detail fBm, one stream per octave
    BiomeGradient = 2,    ///< lattice gradients of the biome filter fBm
    InteriorSample = 3,   ///< random keys for importance and random point sampling
    EdgeSample = 4,       ///< random keys for border point sampling along a tile edge
    FieldSeed = 5,        ///< the jitter of each field's seed in its grid cell
    FieldCrop = 6,        ///< each field's crop and shade
    Hedgerow = 7,         ///< hedgerow tree jitter, gates and sizes along a field boundary
    ScatteredTree = 8,    ///< scattered tree candidates, one per tree cell
    ForestMask = 9,       ///< lattice gradients of the forest mask fBm
    Flock = 10,           ///< each pasture's flock: size and sheep positions
    Cloud = 11,           ///< clouds: placement per tile, and each cloud's shape
    PathTrace = 12,       ///< the path tracer's samples (images only, never tile content)
};

/// The SplitMix64 finaliser (Steele, Lea, Flood, "Fast splittable pseudorandom number
/// generators", OOPSLA 2014): a bijection on 64-bit words with full avalanche.
constexpr uint64_t mix64(uint64_t v) {
    v ^= v >> 30;
    v *= 0xbf58476d1ce4e5b9ull;
    v ^= v >> 27;
    v *= 0x94d049bb133111ebull;
    v ^= v >> 31;
    return v;
}

/// Hash of a seed, a purpose and up to three signed integer coordinates. Each input is folded
/// in through mix64, so (a, b) and (b, a) give unrelated values.
constexpr uint64_t hash_coords(uint64_t seed, HashPurpose purpose, int64_t a, int64_t b = 0,
                               int64_t c = 0) {
    uint64_t h = mix64(seed ^ 0x9e3779b97f4a7c15ull);
    h = mix64(h ^ static_cast<uint64_t>(purpose));
    h = mix64(h ^ static_cast<uint64_t>(a));
    h = mix64(h ^ static_cast<uint64_t>(b) ^ 0x6a09e667f3bcc909ull);
    h = mix64(h ^ static_cast<uint64_t>(c) ^ 0xbb67ae8584caa73bull);
    return h;
}

/// Maps a hash to a double in [0, 1) using its top 53 bits (exact, no rounding).
constexpr double hash_to_unit(uint64_t h) {
    return static_cast<double>(h >> 11) * (1.0 / 9007199254740992.0);
}

/// A 64-bit hash of a byte string, for content hashes and parameter hashes. Stable across
/// machines and builds: it reads the bytes in order, 8 at a time, little-endian.
uint64_t hash_bytes(const void* data, size_t size, uint64_t seed = 0);

/// A hash as 16 lower-case hex digits: how world hashes and content hashes are printed (cache
/// messages, `cache info`, tileset.json, ETags).
std::string hash_hex(uint64_t hash);

} // namespace patchwork
