// JSON on stdout for the commands' --json flags: nlohmann/json does the quoting and escaping
// (a path may hold '"' or '\'), and figures are rounded to the digits they mean.
#pragma once

#include <nlohmann/json.hpp>

#include <cstdio>
#include <cstdlib>
#include <string>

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

/// j as text in the layout the commands have always printed, `{"key": value, "key": value}`
/// (what scripts grep for), with nlohmann/json quoting keys, strings and numbers.
inline std::string json_text(const JsonObject& j) {
    if (!j.is_object()) return j.dump();
    std::string text = "{";
    for (auto it = j.begin(); it != j.end(); ++it) {
        if (it != j.begin()) text += ", ";
        text += JsonObject(it.key()).dump() + ": " + json_text(it.value());
    }
    return text + "}";
}

/// Prints one JSON object and a newline.
inline void print_json(const JsonObject& j) {
    std::printf("%s\n", json_text(j).c_str());
}

} // namespace patchwork::cli
