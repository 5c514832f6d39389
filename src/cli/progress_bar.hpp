// ProgressBar: the one progress display of the tools (bake, bench, render). On a terminal
// (stderr) it redraws one line in place:
//
//   bake: [############                  ] 1200/3000 tiles  410.2 tiles/s  ETA 4 s
//   render: [#########                     ]  31%
//
// Elsewhere (a log, a Slurm job) it prints nothing, or with `lines_off_terminal` one plain line
// every few seconds and at the end: "bake: 1200/3000 tiles, 410.2 tiles/s, ETA 4 s".
#pragma once

#include <chrono>
#include <cstdint>
#include <string>
#include <string_view>

namespace patchwork::cli {

class ProgressBar {
public:
    struct Options {
        std::string unit;               ///< what is counted ("tiles"); empty: show a percentage
        bool lines_off_terminal = false;///< print periodic lines when stderr is not a terminal
        double line_interval_s = 5.0;   ///< between those lines
        double delay_s = 0.0;           ///< draw nothing before this (short runs stay quiet)
        bool quiet = false;             ///< draw nothing at all
    };

    /// `command` starts each line ("bake").
    ProgressBar(std::string command, Options options);
    /// Ends the terminal line, if one was drawn.
    ~ProgressBar();
    ProgressBar(const ProgressBar&) = delete;
    ProgressBar& operator=(const ProgressBar&) = delete;

    /// `done` of `total` (total > 0), and optionally what is being done now.
    void update(uint64_t done, uint64_t total, std::string_view stage = {});

private:
    using Clock = std::chrono::steady_clock;
    std::string command_;
    Options options_;
    bool terminal_;
    bool drawn_ = false;
    Clock::time_point start_;
    double last_line_s_ = -1e300;
};

} // namespace patchwork::cli
