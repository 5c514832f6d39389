#include "cli/stop_signals.hpp"

#include <unistd.h>

namespace patchwork::cli {

namespace {

std::atomic<bool> g_requested{false};
volatile std::sig_atomic_t g_signal = 0;

extern "C" void on_stop_signal(int sig) {
    if (g_requested.load()) {
        // A second signal: stop now, as without the handler.
        std::signal(sig, SIG_DFL);
        ::raise(sig);
        return;
    }
    g_signal = sig;
    g_requested.store(true);
}

} // namespace

StopSignals::StopSignals() {
    g_requested.store(false);
    g_signal = 0;
    struct sigaction sa {};
    sa.sa_handler = on_stop_signal;
    sigemptyset(&sa.sa_mask);
    sa.sa_flags = SA_RESTART;  // interrupted writes and reads go on; the work polls requested()
    sigaction(SIGINT, &sa, &old_int_);
    sigaction(SIGTERM, &sa, &old_term_);
}

StopSignals::~StopSignals() {
    sigaction(SIGINT, &old_int_, nullptr);
    sigaction(SIGTERM, &old_term_, nullptr);
}

const std::atomic<bool>& StopSignals::requested() const { return g_requested; }

int StopSignals::signal() const { return g_signal; }

const char* StopSignals::name() const { return g_signal == SIGINT ? "SIGINT" : g_signal == SIGTERM ? "SIGTERM" : "a signal"; }

} // namespace patchwork::cli
