// Validation, overrides, canonical text and hash of WorldParams. TOML file parsing lives in
// world_params_toml.cpp so that only one file includes toml++.
#include "patchwork/world_params.hpp"

#include "patchwork/error.hpp"
#include "patchwork/hash.hpp"

#include <charconv>
#include <cmath>
#include <type_traits>

namespace patchwork {

namespace {

std::string format_double(double v) {
    char buf[64];
    auto res = std::to_chars(buf, buf + sizeof buf, v);
    std::string s(buf, res.ptr);
    // Keep it a TOML float: "256" would read back as an integer.
    if (s.find_first_of(".eEn") == std::string::npos) s += ".0";
    return s;
}

std::string format_range(const ParamInfo& info) {
    if (!info.choices.empty()) {
        std::string s = "one of";
        for (size_t i = 0; i < info.choices.size(); ++i)
            s += (i ? ", \"" : " \"") + std::string(info.choices[i]) + "\"";
        return s;
    }
    char lo[64], hi[64];
    auto a = std::to_chars(lo, lo + sizeof lo, info.min);
    auto b = std::to_chars(hi, hi + sizeof hi, info.max);
    // The seed's bound, 2^63 - 1, is not a double: say it the way the documentation does.
    const std::string high = info.max >= 9223372036854775807.0 ? "2^63-1" : std::string(hi, b.ptr);
    std::string s = "[" + std::string(lo, a.ptr) + ", " + high + "]";
    if (!info.unit.empty()) s += " " + std::string(info.unit);
    return s;
}

template <class T>
std::string format_value(const ParamInfo& info, const T& v) {
    if constexpr (std::is_same_v<T, int64_t>) return std::to_string(v);
    else if constexpr (std::is_same_v<T, double>) return format_double(v);
    else return "\"" + std::string(mode_name(info, static_cast<size_t>(v))) + "\"";
}

// The value of a mode parameter named `name`, or false for a name it does not have.
template <class Mode>
bool parse_mode(const ParamInfo& info, std::string_view name, Mode& out) {
    for (size_t k = 0; k < info.choices.size(); ++k)
        if (info.choices[k] == name) {
            out = static_cast<Mode>(k);
            return true;
        }
    return false;
}

// The name of a mode value, from the parameter table (the one list of names).
template <class Mode>
std::string_view mode_to_string(Mode mode) {
    std::string_view name;
    const WorldParams defaults;
    visit_params(defaults, [&](const ParamInfo& info, const auto& field) {
        if constexpr (std::is_same_v<std::decay_t<decltype(field)>, Mode>) name = mode_name(info, static_cast<size_t>(mode));
    });
    return name;
}

[[noreturn]] void out_of_range(const ParamInfo& info, const std::string& value) {
    throw Error("parameter " + std::string(info.key) + " = " + value + " is out of range: allowed " +
                format_range(info) + " (" + std::string(info.doc) + ")");
}

bool parse_int(std::string_view s, int64_t& out) {
    auto res = std::from_chars(s.data(), s.data() + s.size(), out);
    return res.ec == std::errc() && res.ptr == s.data() + s.size();
}

bool parse_double(std::string_view s, double& out) {
    if (s.empty()) return false;
    // from_chars does not take a leading '+', TOML does.
    if (s.front() == '+') s.remove_prefix(1);
    if (s == "nan" || s == "inf" || s == "-inf") {
        out = s == "nan" ? NAN : (s == "inf" ? INFINITY : -INFINITY);
        return true;
    }
    auto res = std::from_chars(s.data(), s.data() + s.size(), out);
    out += 0.0;  // −0 is read as 0 (see validate)
    return res.ec == std::errc() && res.ptr == s.data() + s.size();
}

} // namespace

void WorldParams::validate() const {
    visit_params(*this, [](const ParamInfo& info, const auto& v) {
        using T = std::decay_t<decltype(v)>;
        if constexpr (std::is_enum_v<T>) {
            // Only code can make a value outside the enum (parsing takes names).
            if (mode_name(info, static_cast<size_t>(v)).empty())
                throw Error("parameter " + std::string(info.key) + " = " + std::to_string(static_cast<int>(v)) +
                            " is not allowed: expected " + format_range(info));
        } else {
            const double d = static_cast<double>(v);
            if (std::isnan(d) || !(d >= info.min && d <= info.max)) out_of_range(info, format_value(info, v));
            // Every reader (TOML, --set) takes −0 as 0. One set by code is refused: it equals 0
            // but prints as "-0.0", so the canonical TOML, and with it the world's hash and
            // every cache and URL that names the world, would differ from the same world's.
            if (d == 0.0 && std::signbit(d))
                throw Error("parameter " + std::string(info.key) + " is -0.0, a negative zero: set it to 0 (the world's hash would "
                            "differ from that of the same world with 0)");
        }
    });
    if (!(biome.water_threshold < biome.mountain_threshold))
        throw Error("parameter biome.water_threshold = " + format_double(biome.water_threshold) +
                    " must be below biome.mountain_threshold = " +
                    format_double(biome.mountain_threshold));
    if (!(sampling.mix_threshold + sampling.mix_importance + sampling.mix_random > 0.0))
        throw Error("parameters sampling.mix_threshold, sampling.mix_importance and "
                    "sampling.mix_random are all 0: at least one sampler must have a share");
}

void apply_override(WorldParams& params, std::string_view assignment) {
    const size_t eq = assignment.find('=');
    if (eq == std::string_view::npos || eq == 0)
        throw Error("--set " + std::string(assignment) + ": expected key=value, e.g. --set noise.octaves=6");
    auto trim = [](std::string_view s) {
        while (!s.empty() && (s.front() == ' ' || s.front() == '\t')) s.remove_prefix(1);
        while (!s.empty() && (s.back() == ' ' || s.back() == '\t')) s.remove_suffix(1);
        return s;
    };
    const std::string_view key = trim(assignment.substr(0, eq));
    std::string_view value = trim(assignment.substr(eq + 1));
    const bool found = with_param(params, key, [&](const ParamInfo& info, auto& field) {
        using T = std::decay_t<decltype(field)>;
        if constexpr (std::is_same_v<T, int64_t>) {
            if (!parse_int(value, field))
                throw Error("--set " + std::string(key) + "=" + std::string(value) + ": expected an integer");
        } else if constexpr (std::is_same_v<T, double>) {
            if (!parse_double(value, field))
                throw Error("--set " + std::string(key) + "=" + std::string(value) + ": expected a number");
        } else {
            if (value.size() >= 2 && value.front() == '"' && value.back() == '"')
                value = value.substr(1, value.size() - 2);
            if (!parse_mode(info, value, field))
                throw Error("parameter " + std::string(key) + " = \"" + std::string(value) + "\" is not allowed: expected " +
                            format_range(info));
        }
    });
    if (!found) throw Error("--set " + std::string(assignment) + ": unknown parameter '" + std::string(key) + "'");
}

std::string to_canonical_toml(const WorldParams& params) {
    std::string out;
    visit_params(params, [&](const ParamInfo& info, const auto& v) {
        out += std::string(info.key) + " = " + format_value(info, v) + "\n";
    });
    return out;
}

// The mode named `name`, from the parameter table; throws naming the parameter otherwise.
template <class Mode>
Mode mode_from_string(std::string_view name) {
    Mode mode{};
    bool found = false;
    std::string why;
    const WorldParams defaults;
    visit_params(defaults, [&](const ParamInfo& info, const auto& field) {
        if constexpr (std::is_same_v<std::decay_t<decltype(field)>, Mode>) {
            found = parse_mode(info, name, mode);
            if (!found) why = std::string(info.key) + " \"" + std::string(name) + "\" is not allowed: expected " + format_range(info);
        }
    });
    if (!found) throw Error(why);
    return mode;
}

SamplingMode parse_sampling_mode(std::string_view name) { return mode_from_string<SamplingMode>(name); }
ColorMode parse_color_mode(std::string_view name) { return mode_from_string<ColorMode>(name); }

std::string_view to_string(SamplingMode mode) { return mode_to_string(mode); }
std::string_view to_string(ColorMode mode) { return mode_to_string(mode); }

bool parse_mode_name(const ParamInfo& info, std::string_view name, SamplingMode& out) { return parse_mode(info, name, out); }
bool parse_mode_name(const ParamInfo& info, std::string_view name, ColorMode& out) { return parse_mode(info, name, out); }

uint64_t params_hash(const WorldParams& params) {
    const std::string text = to_canonical_toml(params);
    return hash_bytes(text.data(), text.size(), kGeneratorVersion);
}

} // namespace patchwork
