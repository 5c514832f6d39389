// JSON on stdout for the commands' --json flags: nlohmann/json does the quoting and escaping
// (a path may hold '"' or '\'), and figures are rounded to the digits they mean.
#pragma once

#include <nlohmann/json.hpp>

#include <cstdio>
#include <cstdlib>

namespace patchwork::cli {

/// An object whose keys keep the order they were added in.
using JsonObject = nlohmann::ordered_json;

/// v rounded to `digits` significant digits (printed as such: nlohmann writes the shortest
/// decimal that reads back as the same double).
inline double significant(double v, int digits) {
    char text[40];
    std::snprintf(text, sizeof text, "%.*g", digits, v);
    return std::strtod(text, nullptr);
}

/// v rounded to `decimals` places after the point.
inline double decimals(double v, int places) {
    char text[64];
    std::snprintf(text, sizeof text, "%.*f", places, v);
    return std::strtod(text, nullptr);
}

/// Prints one JSON object and a newline.
inline void print_json(const JsonObject& j) {
    const std::string text = j.dump();
    std::printf("%s\n", text.c_str());
}

} // namespace patchwork::cli
