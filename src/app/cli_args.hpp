// Command-line parsing shared by every `patchwork` command.
//
// Arguments are `--name value` or `--name=value` options and `--flag` switches. Every command
// takes the world options --world FILE, --seed N and --set key=value (repeatable).
#pragma once

#include "patchwork/error.hpp"
#include "patchwork/region.hpp"
#include "patchwork/world_params.hpp"

#include <glm/vec2.hpp>
#include <glm/vec3.hpp>

#include <optional>
#include <string>
#include <vector>

namespace patchwork::cli {

/// The help text of the world options, shared by every tool.
extern const char* const kWorldOptionsHelp;

/// A bad command line: main prints the message and the command's usage line, exits 2.
class UsageError : public Error {
public:
    using Error::Error;
};

/// One option a command accepts.
struct OptionSpec {
    std::string name;      ///< without the dashes
    bool takes_value = true;
    bool repeatable = false;
};

/// Parsed arguments of one command.
class Args {
public:
    /// Parses argv against `specs` (the world options are added automatically). Unknown
    /// options, missing values and stray positional arguments throw UsageError.
    Args(const std::string& command, const std::vector<std::string>& argv, std::vector<OptionSpec> specs);

    bool has(const std::string& name) const;
    /// The value of an option given once; nullopt when absent.
    std::optional<std::string> get(const std::string& name) const;
    /// The value of a required option; throws UsageError naming it when absent.
    std::string required(const std::string& name) const;
    /// All values of a repeatable option, in order.
    std::vector<std::string> all(const std::string& name) const;
    /// Integer option in [lo, hi]; throws UsageError for non-integers and out-of-range values.
    std::optional<int64_t> get_int(const std::string& name, int64_t lo, int64_t hi) const;
    /// Number option in (lo, hi] (lo excluded, so "positive" is lo = 0); throws UsageError for
    /// non-numbers, NaN, infinities and out-of-range values.
    std::optional<double> get_number(const std::string& name, double lo, double hi) const;

    /// --world FILE (or the built-in default world), then --seed, then each --set, then validate().
    WorldParams world() const;

private:
    std::string command_;
    std::vector<std::pair<std::string, std::string>> values_;
};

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

/// Parses a --levels value "A:B" (or "A"): 0 <= A <= B <= kMaxLevel; throws UsageError naming
/// the option otherwise.
void parse_levels(const std::string& text, int& level_min, int& level_max);

} // namespace patchwork::cli
