// Small measurement helpers shared by the tools (bench, viewer): order statistics and the
// process's peak resident memory.
#pragma once

#include <algorithm>
#include <cmath>
#include <fstream>
#include <string>
#include <vector>

namespace patchwork::cli {

/// The q-quantile (0 .. 1) by the nearest-rank method; 0 for no values.
inline double percentile(std::vector<double> v, double q) {
    if (v.empty()) return 0.0;
    std::sort(v.begin(), v.end());
    const double rank = std::ceil(q * static_cast<double>(v.size()));
    return v[static_cast<size_t>(std::clamp(rank, 1.0, static_cast<double>(v.size()))) - 1];
}

/// The median (the mean of the two middle values for an even count); 0 for no values.
inline double median(std::vector<double> v) {
    if (v.empty()) return 0.0;
    std::sort(v.begin(), v.end());
    return v.size() % 2 ? v[v.size() / 2] : 0.5 * (v[v.size() / 2 - 1] + v[v.size() / 2]);
}

/// A memory line of /proc/self/status ("VmHWM", "VmRSS") in MiB, 0 where /proc is not available.
inline double status_mib(const std::string& key) {
    std::ifstream in("/proc/self/status");
    std::string line;
    while (std::getline(in, line))
        if (line.rfind(key + ":", 0) == 0) return std::stod(line.substr(key.size() + 1)) / 1024.0;
    return 0.0;
}

/// Peak resident set size of this process in MiB (VmHWM), 0 where /proc is not available.
inline double peak_rss_mb() { return status_mib("VmHWM"); }
/// Resident set size of this process now in MiB (VmRSS), 0 where /proc is not available.
inline double rss_mib() { return status_mib("VmRSS"); }

} // namespace patchwork::cli
