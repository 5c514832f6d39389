#include "cli/progress_bar.hpp"

#include <unistd.h>

#include <algorithm>
#include <cinttypes>
#include <cstdio>

namespace patchwork::cli {

ProgressBar::ProgressBar(std::string command, Options options)
    : command_(std::move(command)), options_(std::move(options)), terminal_(::isatty(STDERR_FILENO) != 0), start_(Clock::now()) {}

ProgressBar::~ProgressBar() {
    if (drawn_) std::fprintf(stderr, "\n");
}

void ProgressBar::update(uint64_t done, uint64_t total, std::string_view stage) {
    if (options_.quiet || total == 0) return;
    const double seconds = std::chrono::duration<double>(Clock::now() - start_).count();
    if (seconds < options_.delay_s && done < total) return;
    const double rate = seconds > 0.0 ? static_cast<double>(done) / seconds : 0.0;
    const double eta = rate > 0.0 ? static_cast<double>(total - std::min(done, total)) / rate : 0.0;
    const char* unit = options_.unit.c_str();
    if (terminal_) {
        constexpr int kWidth = 30;
        const int filled = static_cast<int>(kWidth * std::min(done, total) / total);
        std::fprintf(stderr, "\r%s: [%.*s%*s]", command_.c_str(), filled, "##############################", kWidth - filled, "");
        if (options_.unit.empty())
            std::fprintf(stderr, " %3.0f%%", 100.0 * static_cast<double>(done) / static_cast<double>(total));
        else
            std::fprintf(stderr, " %" PRIu64 "/%" PRIu64 " %s  %.1f %s/s  ETA %.0f s", done, total, unit, rate, unit, eta);
        if (!stage.empty()) std::fprintf(stderr, "  %-16.*s", static_cast<int>(stage.size()), stage.data());
        std::fprintf(stderr, " ");
        drawn_ = true;
    } else if (options_.lines_off_terminal && (seconds - last_line_s_ >= options_.line_interval_s || done == total)) {
        if (options_.unit.empty())
            std::fprintf(stderr, "%s: %.0f%%\n", command_.c_str(), 100.0 * static_cast<double>(done) / static_cast<double>(total));
        else
            std::fprintf(stderr, "%s: %" PRIu64 "/%" PRIu64 " %s, %.1f %s/s, ETA %.0f s\n", command_.c_str(), done, total, unit, rate,
                         unit, eta);
        last_line_s_ = seconds;
    }
}

} // namespace patchwork::cli
