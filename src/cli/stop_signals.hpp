// StopSignals: SIGINT and SIGTERM turned into a request to stop, for the long commands (bake,
// export) that finish what is in flight, keep what is done and exit 128 + the signal's number,
// instead of dying with a file half-written. A second signal while stopping ends the process
// at once, as the default action would.
#pragma once

#include <atomic>
#include <csignal>

namespace patchwork::cli {

class StopSignals {
public:
    /// Installs the handlers (one StopSignals at a time); the destructor puts back the old ones.
    StopSignals();
    ~StopSignals();
    StopSignals(const StopSignals&) = delete;
    StopSignals& operator=(const StopSignals&) = delete;

    /// Set (by the handler) when a signal came: poll it between units of work.
    const std::atomic<bool>& requested() const;
    /// The signal that came (SIGINT, SIGTERM), or 0.
    int signal() const;
    /// "SIGINT", "SIGTERM".
    const char* name() const;
    /// The exit status a stopped command returns: 128 + the signal (130, 143), as a shell reports
    /// a process the signal killed.
    int exit_status() const { return 128 + signal(); }

private:
    struct sigaction old_int_ {}, old_term_ {};
};

} // namespace patchwork::cli
