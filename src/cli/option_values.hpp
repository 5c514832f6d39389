// The values of command-line options that are more than a number or a word: positions, scales,
// regions, sizes, level ranges, shards, output paths. Each parser throws UsageError naming the
// option and the value; CommandLine::value() declares an option parsed by one of them.
#pragma once

#include "cli/command_line.hpp"

#include "patchwork/region.hpp"

#include <glm/vec2.hpp>
#include <glm/vec3.hpp>

#include <cstdint>
#include <string>

namespace patchwork::cli {

/// A library's parser of a name (parse_render_mode, parse_color_mode: they throw
/// patchwork::Error) as the parser of --`option`'s value: a refusal becomes a UsageError
/// naming the option.
template <class Parse>
auto parsed_by(std::string option, Parse parse) {
    return [option = std::move(option), parse](const std::string& text) {
        try {
            return parse(text);
        } catch (const UsageError&) {
            throw;
        } catch (const Error& e) {
            throw UsageError("--" + option + ": " + e.what());
        }
    };
}

/// Parses "X,Y,Z" (finite numbers, metres) for option --`option`; throws UsageError otherwise.
glm::dvec3 parse_vec3(const std::string& option, const std::string& text);

/// Throws UsageError naming --`option` when a position's x or z lies beyond 2^50 tiles of
/// `tile_size_m` from the origin (the world's extent for any view; DESIGN.md §2).
void check_in_world(const std::string& option, const glm::dvec3& p, double tile_size_m);

/// Parses a region option ("X0:X1,Z0:Z1", level-0 tiles, inclusive); throws UsageError naming
/// --`option` when it is malformed, reversed, outside the world or 2^31 tiles or more along an axis.
TileRegion parse_region_option(const std::string& option, const std::string& text);

/// Throws UsageError naming --`option` when `path` cannot be an output file: it is a directory,
/// or its directory does not exist. Checked before the work that writes it.
void check_output_file(const std::string& option, const std::string& path);

/// Parses a --size value "WxH", each 8 .. 8192 pixels; throws UsageError otherwise.
glm::ivec2 parse_size(const std::string& text);

/// Parses "X,Y,Z" scales for --`option`: three numbers in (0, `max`]; throws UsageError otherwise.
glm::dvec3 parse_scale(const std::string& option, const std::string& text, double max);

/// A range of levels, inclusive.
struct LevelRange {
    int min = 0, max = 0;
};

/// Parses a --levels value "A:B" (or "A"): 0 <= A <= B <= kMaxLevel; throws UsageError naming
/// the option otherwise.
LevelRange parse_levels(const std::string& text);

/// One slice of a bake: the K-th of N (0 <= K < N).
struct Shard {
    uint32_t k = 0, n = 1;
};

/// Parses a --shard value "K/N"; throws UsageError otherwise.
Shard parse_shard(const std::string& text);

/// Under Slurm, the cores the task asked for ($SLURM_CPUS_PER_TASK, 1..1024), not every core
/// of the node: the default of --threads for bake and export. 0 (one per core) elsewhere.
int slurm_task_threads();

} // namespace patchwork::cli
