#include "cli_args.hpp"

#include "patchwork/tile_coord.hpp"

#include <algorithm>
#include <charconv>
#include <cmath>
#include <cstdio>
#include <filesystem>

namespace patchwork::cli {

namespace {
std::string format_number(double v) {
    char buf[32];
    std::snprintf(buf, sizeof buf, "%g", v);
    return buf;
}
} // namespace

const char* const kWorldOptionsHelp =
    "World options (every command):\n"
    "  --world FILE       world parameters (TOML); default: the built-in default world\n"
    "                     (data-files/worlds/default.toml holds the same values)\n"
    "  --seed N           world seed, 0 .. 2^63-1 (shorthand for --set seed=N)\n"
    "  --set KEY=VALUE    override one parameter, dotted keys as in the TOML (repeatable)\n";

Args::Args(const std::string& command, const std::vector<std::string>& argv, std::vector<OptionSpec> specs)
    : command_(command) {
    specs.push_back({"world"});
    specs.push_back({"seed"});
    specs.push_back({"set", true, true});
    for (size_t k = 0; k < argv.size(); ++k) {
        const std::string& a = argv[k];
        if (a.rfind("--", 0) != 0 || a.size() == 2)
            throw UsageError("unexpected argument '" + a + "'");
        std::string name = a.substr(2), value;
        bool inline_value = false;
        if (const size_t eq = name.find('='); eq != std::string::npos) {
            value = name.substr(eq + 1);
            name = name.substr(0, eq);
            inline_value = true;
        }
        const auto spec = std::find_if(specs.begin(), specs.end(), [&](const OptionSpec& s) { return s.name == name; });
        if (spec == specs.end()) throw UsageError("unknown option '--" + name + "' for '" + command + "'");
        if (spec->takes_value && !inline_value) {
            if (k + 1 >= argv.size()) throw UsageError("option '--" + name + "' needs a value");
            value = argv[++k];
        } else if (!spec->takes_value && inline_value) {
            throw UsageError("option '--" + name + "' takes no value");
        }
        if (!spec->repeatable && has(name)) throw UsageError("option '--" + name + "' given twice");
        values_.emplace_back(name, value);
    }
}

bool Args::has(const std::string& name) const {
    return std::any_of(values_.begin(), values_.end(), [&](const auto& v) { return v.first == name; });
}

std::optional<std::string> Args::get(const std::string& name) const {
    for (const auto& [n, v] : values_)
        if (n == name) return v;
    return std::nullopt;
}

std::string Args::required(const std::string& name) const {
    if (auto v = get(name)) return *v;
    throw UsageError("'" + command_ + "' needs --" + name);
}

std::vector<std::string> Args::all(const std::string& name) const {
    std::vector<std::string> out;
    for (const auto& [n, v] : values_)
        if (n == name) out.push_back(v);
    return out;
}

std::optional<int64_t> Args::get_int(const std::string& name, int64_t lo, int64_t hi) const {
    const auto v = get(name);
    if (!v) return std::nullopt;
    int64_t out = 0;
    const auto res = std::from_chars(v->data(), v->data() + v->size(), out);
    if (res.ec != std::errc() || res.ptr != v->data() + v->size() || v->empty())
        throw UsageError("--" + name + " " + *v + ": expected an integer");
    if (out < lo || out > hi)
        throw UsageError("--" + name + " " + *v + ": out of range [" + std::to_string(lo) + ", " + std::to_string(hi) + "]");
    return out;
}

std::optional<double> Args::get_number(const std::string& name, double lo, double hi) const {
    const auto v = get(name);
    if (!v) return std::nullopt;
    double out = 0.0;
    const auto res = std::from_chars(v->data(), v->data() + v->size(), out);
    if (res.ec != std::errc() || res.ptr != v->data() + v->size() || v->empty() || !std::isfinite(out))
        throw UsageError("--" + name + " " + *v + ": expected a number");
    if (!(out > lo && out <= hi))
        throw UsageError("--" + name + " " + *v + ": out of range (" + format_number(lo) + ", " + format_number(hi) + "]");
    return out;
}

WorldParams Args::world() const {
    WorldParams p = has("world") ? load_world_file(*get("world")) : WorldParams{};
    if (auto seed = get_int("seed", 0, INT64_MAX)) p.seed = *seed;
    for (const std::string& s : all("set")) apply_override(p, s);
    p.validate();
    return p;
}

glm::dvec3 parse_vec3(const std::string& option, const std::string& text) {
    glm::dvec3 v;
    const char* p = text.data();
    const char* end = text.data() + text.size();
    for (int k = 0; k < 3; ++k) {
        const auto r = std::from_chars(p, end, v[k]);
        if (r.ec != std::errc() || !std::isfinite(v[k])) throw UsageError("--" + option + " " + text + ": expected X,Y,Z in metres");
        p = r.ptr;
        if (k < 2) {
            if (p == end || *p != ',') throw UsageError("--" + option + " " + text + ": expected X,Y,Z in metres");
            ++p;
        }
    }
    if (p != end) throw UsageError("--" + option + " " + text + ": expected X,Y,Z in metres");
    return v;
}

void check_in_world(const std::string& option, const glm::dvec3& p, double tile_size_m) {
    const double limit = 1125899906842624.0 * tile_size_m;  // 2^50 tiles
    if (!(std::abs(p.x) <= limit && std::abs(p.z) <= limit))
        throw UsageError("--" + option + ": x and z must lie within ±2^50 tiles (±" + format_number(limit) + " m) of the origin");
}

TileRegion parse_region_option(const std::string& option, const std::string& text) {
    try {
        return parse_region(text);
    } catch (const Error& e) {
        throw UsageError("--" + option + ": " + e.what());
    }
}

void check_output_file(const std::string& option, const std::string& path) {
    std::error_code ec;
    const std::filesystem::path target(path);
    if (path.empty()) throw UsageError("--" + option + ": expected a file name");
    if (std::filesystem::is_directory(target, ec)) throw UsageError("--" + option + " " + path + ": is a directory");
    const std::filesystem::path parent = target.parent_path();
    if (!parent.empty() && !std::filesystem::is_directory(parent, ec))
        throw UsageError("--" + option + " " + path + ": no directory '" + parent.string() + "'");
}

glm::ivec2 parse_size(const std::string& s) {
    const size_t x = s.find('x');
    int w = 0, h = 0;
    const auto a = std::from_chars(s.data(), s.data() + (x == std::string::npos ? 0 : x), w);
    const auto b = x == std::string::npos ? a : std::from_chars(s.data() + x + 1, s.data() + s.size(), h);
    if (x == std::string::npos || a.ec != std::errc() || b.ec != std::errc() || b.ptr != s.data() + s.size() || w < 8 || h < 8 ||
        w > 8192 || h > 8192)
        throw UsageError("--size " + s + ": expected WxH, each 8 .. 8192, e.g. --size 1920x1080");
    return {w, h};
}

void parse_levels(const std::string& text, int& level_min, int& level_max) {
    const auto bad = [&]() -> UsageError {
        return UsageError("--levels " + text + ": expected A:B with 0 <= A <= B <= " + std::to_string(kMaxLevel) + ", e.g. --levels 0:6");
    };
    const auto num = [&](std::string_view v, int& out) {
        const auto r = std::from_chars(v.data(), v.data() + v.size(), out);
        if (v.empty() || r.ec != std::errc() || r.ptr != v.data() + v.size() || out < 0 || out > kMaxLevel) throw bad();
    };
    const size_t colon = text.find(':');
    num(std::string_view(text).substr(0, colon), level_min);
    level_max = level_min;
    if (colon != std::string::npos) num(std::string_view(text).substr(colon + 1), level_max);
    if (level_min > level_max) throw bad();
}

} // namespace patchwork::cli
