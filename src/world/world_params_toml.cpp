// Loading WorldParams from TOML with toml++. Every leaf of the document must be a known
// parameter of the right type; anything else is reported with its file, line and key.
#include "patchwork/error.hpp"
#include "patchwork/world_params.hpp"

#include <filesystem>
#include <fstream>
#include <sstream>
#include <type_traits>

#include <toml++/toml.h>

namespace patchwork {

namespace {

// "\"adaptive\", \"paper\"": a mode's names, for messages.
std::string choices_text(const ParamInfo& info) {
    std::string s;
    for (size_t k = 0; k < info.choices.size(); ++k) s += (k ? ", \"" : "\"") + std::string(info.choices[k]) + "\"";
    return s;
}

std::string where(std::string_view source, const toml::node& node) {
    const auto& src = node.source();
    return std::string(source) + ":" + std::to_string(src.begin.line);
}

void apply_table(WorldParams& params, const toml::table& table, const std::string& prefix,
                 std::string_view source) {
    for (const auto& [k, entry] : table) {
        // A plain reference: a lambda may not capture a structured binding before C++20's
        // P1091 (clang 14 rejects it).
        const toml::node& node = entry;
        const std::string key = prefix.empty() ? std::string(k.str()) : prefix + "." + std::string(k.str());
        if (const auto* sub = node.as_table()) {
            apply_table(params, *sub, key, source);
            continue;
        }
        const bool found = with_param(params, key, [&](const ParamInfo& info, auto& field) {
            using T = std::decay_t<decltype(field)>;
            if constexpr (std::is_same_v<T, int64_t>) {
                if (auto v = node.value_exact<int64_t>()) field = *v;
                else throw Error(where(source, node) + ": " + key + " must be an integer");
            } else if constexpr (std::is_same_v<T, double>) {
                if (auto v = node.value<double>(); v && (node.is_floating_point() || node.is_integer()))
                    field = *v + 0.0;  // −0 is read as 0 (WorldParams::validate)
                else throw Error(where(source, node) + ": " + key + " must be a number");
            } else {
                const auto v = node.value_exact<std::string>();
                if (!v) throw Error(where(source, node) + ": " + key + " must be a string");
                if (!parse_mode_name(info, *v, field))
                    throw Error(where(source, node) + ": " + key + " = \"" + *v + "\" is not one of " + choices_text(info));
            }
        });
        if (!found) throw Error(where(source, node) + ": unknown parameter '" + key + "'");
    }
}

} // namespace

WorldParams parse_world_toml(std::string_view text, std::string_view source) {
    toml::table table;
    try {
        table = toml::parse(text, source);
    } catch (const toml::parse_error& e) {
        throw Error(std::string(source) + ":" + std::to_string(e.source().begin.line) + ": " +
                    std::string(e.description()));
    }
    WorldParams params;
    apply_table(params, table, "", source);
    return params;
}

WorldParams load_world_file(const std::string& path) {
    // A directory opens as a stream on Linux and reads as empty (the default world): refuse
    // anything that is not a regular file, and anything too large to be a world file.
    std::error_code ec;
    const auto status = std::filesystem::status(path, ec);
    if (ec || !std::filesystem::exists(status)) throw Error("cannot read world file '" + path + "': no such file");
    if (!std::filesystem::is_regular_file(status)) throw Error("world file '" + path + "' is not a regular file");
    constexpr uintmax_t kMaxWorldFileBytes = 1 << 20;
    if (std::filesystem::file_size(path, ec) > kMaxWorldFileBytes)
        throw Error("world file '" + path + "' is larger than 1 MiB: not a world file");
    std::ifstream in(path, std::ios::binary);
    if (!in) throw Error("cannot read world file '" + path + "'");
    std::ostringstream ss;
    ss << in.rdbuf();
    if (in.bad()) throw Error("cannot read world file '" + path + "'");
    return parse_world_toml(ss.str(), path);
}

} // namespace patchwork
